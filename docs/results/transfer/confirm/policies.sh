# The policies of the confirmation-run transfer study (sourced by study.sh and study-full.sh): the
# best test's policy of Table 1's 10 training seeds (1000-1009) of its 5 representations, from the
# default reproduction `qnav reproduce --out repro` in the directory the study is run in.
# Q overrides the binary; SEEDS and REPRS narrow the set (study-full.sh takes 5 seeds of 3).
q=${Q:-qnav}
R="$PWD/repro/runs/table1"
SEEDS=${SEEDS:-1000 1001 1002 1003 1004 1005 1006 1007 1008 1009}
# policies REPRS: the best-policy files of those representations for $SEEDS, into the array P.
policies() {
  P=()
  for r in $1; do
    for s in $SEEDS; do P+=("$R/$r/seed-$s/best-policy.qnav"); done
  done
}
policies "${REPRS:-color-rlpr color-grlpr coordinates color-distance color-only}"
mkdir -p "${STUDY:-confirm}" && cd "${STUDY:-confirm}"
