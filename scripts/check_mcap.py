#!/usr/bin/env python3
"""Decode every message of qnav MCAP recordings with Foxglove's official Python packages.

    python3 scripts/check_mcap.py run.mcap [more.mcap ...] [--topics /tf,/scan,...]

Needs `mcap`, `mcap-protobuf-support` and `foxglove-schemas-protobuf` (pip). For each file it
checks, and exits non-zero on the first file that fails any of them:
- the file is complete (summary and footer), its CRCs hold and its chunks are zstd-compressed;
  a file without a footer or a summary (a run that was killed) fails with a message that says so
  and names `qnav record repair`, which recovers its complete chunks;
- every protobuf message decodes through mcap_protobuf's DecoderFactory *and* through the
  compiled class of foxglove-schemas-protobuf named by its schema (`foxglove.<Name>`), and both
  decodings agree;
- every JSON message parses (json.loads) and has the keys its JSON Schema requires;
- log times never decrease in file order and increase strictly on each channel; publish time
  equals log time; every timestamp inside a message equals its log time (simulation time);
- the summary's message count matches the messages read; every topic of --topics has messages.
"""

import argparse
import importlib
import json
import sys
from collections import Counter

try:
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
except ImportError as e:  # say what to install rather than a bare traceback
    sys.exit(f"check_mcap: {e}; install mcap, mcap-protobuf-support and foxglove-schemas-protobuf")


class Failure(Exception):
    pass


class Truncated(Failure):
    """The file has no footer or no summary: printed as is, without FAILED."""


MAGIC = b"\x89MCAP0\r\n"
FOOTER_OPCODE = 0x02
FOOTER_LEN = 1 + 8 + 8 + 8 + 4  # opcode, record length, summary start, summary offset start, CRC


def check_ends(path):
    """Fails unless the file starts with the MCAP magic and ends with a footer and the magic.

    make_reader seeks to the footer first: on a file cut short it reads garbage or nothing, so a
    cut file is told apart here, before it."""
    repair = f"`qnav record repair {path} -o FIXED.mcap`"
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
        if not head:
            raise Failure("the file is empty")
        if len(head) < len(MAGIC) and MAGIC.startswith(head):
            raise Failure(f"only {len(head)} bytes, cut inside the MCAP magic: nothing to recover")
        if head != MAGIC:
            raise Failure("not an MCAP file (it does not begin with the MCAP magic)")
        size = f.seek(0, 2)
        footer = None
        if size >= 2 * len(MAGIC) + FOOTER_LEN:
            f.seek(size - len(MAGIC) - FOOTER_LEN)
            footer = f.read(FOOTER_LEN + len(MAGIC))
    if (footer is None or footer[-len(MAGIC):] != MAGIC or footer[0] != FOOTER_OPCODE
            or int.from_bytes(footer[1:9], "little") != FOOTER_LEN - 9):
        raise Truncated(f"no footer: the recording was cut (killed?); {repair} recovers its "
                        "complete chunks")
    if int.from_bytes(footer[9:17], "little") == 0:
        raise Truncated(f"no summary: the file was written without one; {repair} rebuilds it")


def stamp_ns(t):
    """A Foxglove timestamp (protobuf Timestamp or JSON {sec, nsec}) in nanoseconds."""
    if isinstance(t, dict):
        return t["sec"] * 1_000_000_000 + t["nsec"]
    return t.seconds * 1_000_000_000 + t.nanos


def inner_stamps(msg):
    """Every timestamp a Foxglove message carries: its own and those of its parts."""
    name = msg.DESCRIPTOR.name
    if name == "FrameTransforms":
        return [t.timestamp for t in msg.transforms]
    if name == "SceneUpdate":
        return [e.timestamp for e in msg.entities] + [d.timestamp for d in msg.deletions]
    if msg.DESCRIPTOR.fields_by_name.get("timestamp") is not None:
        return [msg.timestamp]
    return []


def official_class(schema_name):
    """foxglove.LaserScan -> foxglove_schemas_protobuf.LaserScan_pb2.LaserScan."""
    package, _, name = schema_name.partition(".")
    if package != "foxglove" or not name:
        raise Failure(f"schema {schema_name!r} is not one of Foxglove's well-known schemas")
    module = importlib.import_module(f"foxglove_schemas_protobuf.{name}_pb2")
    return getattr(module, name)


def check(path, topics_required):
    decoders = {}
    counts = Counter()
    last_any = None
    last_on = {}
    required_keys = {}
    check_ends(path)
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        header = reader.get_header()
        summary = reader.get_summary()
        if summary is None:
            raise Failure("no summary: the file is incomplete (interrupted run?)")
        compressions = {c.compression for c in summary.chunk_indexes}
        if compressions - {"zstd"}:
            raise Failure(f"chunks compressed with {sorted(compressions)}; expected zstd")
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            where = f"{channel.topic} message {message.sequence} at {message.log_time} ns"
            if message.publish_time != message.log_time:
                raise Failure(f"{where}: publish time {message.publish_time} != log time")
            if last_any is not None and message.log_time < last_any:
                raise Failure(f"{where}: log time went back from {last_any}")
            prev = last_on.get(channel.id)
            if prev is not None and message.log_time <= prev:
                raise Failure(f"{where}: not after the channel's previous message ({prev})")
            last_any = message.log_time
            last_on[channel.id] = message.log_time
            if channel.message_encoding == "protobuf":
                if schema is None or schema.encoding != "protobuf":
                    raise Failure(f"{where}: protobuf message without a protobuf schema")
                key = channel.id
                if key not in decoders:
                    decoders[key] = (DecoderFactory().decoder_for("protobuf", schema),
                                     official_class(schema.name))
                decode, cls = decoders[key]
                msg = decode(message.data)
                if msg.DESCRIPTOR.full_name != schema.name:
                    raise Failure(f"{where}: decoded as {msg.DESCRIPTOR.full_name}, schema {schema.name}")
                official = cls.FromString(message.data)
                if official.SerializeToString() != msg.SerializeToString():
                    raise Failure(f"{where}: the official {schema.name} class decodes it differently")
                stamps = inner_stamps(official)
            elif channel.message_encoding == "json":
                if schema is None or schema.encoding != "jsonschema":
                    raise Failure(f"{where}: JSON message without a JSON Schema")
                if channel.id not in required_keys:
                    js = json.loads(schema.data)
                    if js.get("type") != "object":
                        raise Failure(f"{channel.topic}: JSON Schema is not of type object")
                    required_keys[channel.id] = js.get("required", [])
                msg = json.loads(message.data)
                missing = [k for k in required_keys[channel.id] if k not in msg]
                if missing:
                    raise Failure(f"{where}: lacks {missing}")
                stamps = [msg["timestamp"]] if "timestamp" in msg else []
            else:
                raise Failure(f"{where}: unexpected message encoding {channel.message_encoding!r}")
            for s in stamps:
                if stamp_ns(s) != message.log_time:
                    raise Failure(f"{where}: inner timestamp {stamp_ns(s)} != log time")
            counts[channel.topic] += 1
    total = sum(counts.values())
    if summary.statistics is not None and summary.statistics.message_count != total:
        raise Failure(f"summary counts {summary.statistics.message_count} messages, read {total}")
    empty = [t for t in topics_required if counts[t] == 0]
    if empty:
        raise Failure(f"no messages on {empty}")
    print(f"{path}: {total} messages decoded on {len(counts)} topics "
          f"({header.library}): " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--topics", default="", help="comma-separated topics that must have messages")
    args = parser.parse_args()
    required = [t for t in args.topics.split(",") if t]
    failed = 0
    for path in args.files:
        try:
            check(path, required)
        except Truncated as e:
            print(f"{path}: {e}", file=sys.stderr)
            failed += 1
        except Failure as e:
            print(f"{path}: FAILED: {e}", file=sys.stderr)
            failed += 1
        except Exception as e:  # a decoder error is a failure of the file, with its cause
            print(f"{path}: FAILED: {type(e).__name__}: {e}", file=sys.stderr)
            failed += 1
    if failed:
        sys.exit(f"check_mcap: {failed} of {len(args.files)} files failed")


if __name__ == "__main__":
    main()
