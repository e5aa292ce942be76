# lib.sh: what the before/after benchmark scripts share (sourced, not run).
# median: "median (min-max)" of the numbers on stdin, one per line; mid: the median alone.
median() { sort -g | awk '{v[NR] = $1} END {printf "%.3f (%.3f-%.3f)", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR]}'; }
mid() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
