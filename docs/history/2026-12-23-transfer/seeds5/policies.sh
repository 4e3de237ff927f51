# The 20 policies of the 5-seed studies (sourced by study.sh and study-full.sh): the best test's
# policy of 5 training seeds of 4 representations, from the directory the study is run in.
q=qnav
R="$PWD/repro/runs/table1"
P=()
for r in color-rlpr color-grlpr coordinates color-distance; do
  for s in 0 1 2 3 4; do P+=("$R/$r/seed-$s/best-policy.qnav"); done
done
mkdir -p study5 && cd study5
