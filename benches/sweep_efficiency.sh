#!/usr/bin/env bash
# Sweep efficiency of the user binary: the same sweep (64 runs of a double
# pendulum to t = 1000 at rtol 1e-10) with RAYON_NUM_THREADS=1 and =2,
# alternating, five rounds; prints the wall times, their medians and
# T1 / (2 T2). Build first: `cargo build --release`. Timings depend on the
# machine's load; nothing asserts them.
set -euo pipefail
cd "$(dirname "$0")/.."
mech=target/release/mech
model=$(mktemp --suffix=.mech)
cat > "$model" <<'MODEL'
param m1 = 1, m2 = 1, l1 = 1, l2 = 1, g = 9.81, A = 1
coord theta1: angle, theta2: angle
let r1 = l1*(sin(theta1), -cos(theta1))
let r2 = r1 + l2*(sin(theta2), -cos(theta2))
particle b1 mass m1 at r1
particle b2 mass m2 at r2
gravity (0, -g)
init theta1 = A, theta2 = 0
MODEL
times=()
for round in 1 2 3 4 5; do
  for threads in 1 2; do
    start=$(date +%s.%N)
    RAYON_NUM_THREADS=$threads "$mech" sweep "$model" A 0.1 2.5 --steps 64 \
      --command "simulate 1000 rtol 1e-10 atol 1e-10" > /dev/null
    end=$(date +%s.%N)
    times+=("$threads $(echo "$end - $start" | bc)")
  done
done
rm -f "$model"
printf '%s\n' "${times[@]}" | sed 's/^/threads /; s/$/ s/'
median() { printf '%s\n' "${times[@]}" | awk -v k="$1" '$1 == k { print $2 }' | sort -g | sed -n 3p; }
t1=$(median 1)
t2=$(median 2)
echo "median T1 = $t1 s, T2 = $t2 s, efficiency T1/(2 T2) = $(echo "scale=3; $t1 / (2 * $t2)" | bc)"
