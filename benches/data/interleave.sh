#!/bin/sh
# Interleaved wall-time comparison of two builds of the assembly bench.
#
#   benches/data/interleave.sh A_BINARY B_BINARY [ROUNDS] [EVALUATIONS]
#
# Runs each binary ROUNDS times (default 10) in turn, A B A B ..., each evaluating the
# assembly's right-hand side EVALUATIONS times (default 400000, MTA_BENCH_PROFILE), and
# prints the smallest wall time of each. Interleaving spreads the host's varying load over
# both builds; the minimum is the least disturbed run. The times include the bench's set-up
# (a 10 s run), the same for both.
set -eu
a=$1
b=$2
rounds=${3:-10}
evals=${4:-400000}
min_a=""
min_b=""
now() { date +%s.%N; }
i=0
while [ "$i" -lt "$rounds" ]; do
    for side in a b; do
        if [ "$side" = a ]; then bin=$a; else bin=$b; fi
        t0=$(now)
        MTA_BENCH_PROFILE=$evals "$bin" > /dev/null 2>&1
        t=$(echo "$(now) - $t0" | bc)
        if [ "$side" = a ]; then
            if [ -z "$min_a" ] || [ "$(echo "$t < $min_a" | bc)" = 1 ]; then min_a=$t; fi
        else
            if [ -z "$min_b" ] || [ "$(echo "$t < $min_b" | bc)" = 1 ]; then min_b=$t; fi
        fi
    done
    i=$((i + 1))
done
echo "A $a: min $min_a s"
echo "B $b: min $min_b s"
echo "B - A: $(echo "$min_b - $min_a" | bc) s over $evals evaluations"
