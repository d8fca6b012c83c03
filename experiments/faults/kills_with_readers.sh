#!/bin/sh
# Kills with readers running, by the thousand: KilledTeach.ReadersMeetOnlyCommittedStatesAndNoErrorButBusy
# (tests/apps/teach_crash_test.cpp) in rounds of 1,000 kills, each on a fresh memory with its own
# seed of the kill moments (a memory taught by thousands of acknowledged teaches would make the
# later rounds slower, not harsher). Each round's line goes to OUT/round_SEED.txt.
#
#   nice -n 10 experiments/faults/kills_with_readers.sh 10000 [BUILD] [OUT] [FIRST]
#
# BUILD defaults to build/, OUT to experiments/results/faults; FIRST (default 1) is the first
# round's number (and seed), to go on from an earlier run. Stops at the first failed round.
set -eu
total=${1:?usage: kills_with_readers.sh KILLS [BUILD] [OUT] [FIRST]}
build=${2:-build}
out=${3:-experiments/results/faults}
first=${4:-1}
program="$build/tests/apps/oe3d_apps_tests"
[ -x "$program" ] || { echo "kills_with_readers.sh: $program not built" >&2; exit 2; }
mkdir -p "$out"
round=$first
while [ $(((round - first + 1) * 1000)) -le "$total" ] || [ "$round" -eq "$first" ]; do
    kills=1000
    [ "$total" -lt 1000 ] && kills=$total
    log="$out/round_$round.txt"
    echo "round $round: $kills kills, seed $round, started $(date -u +%FT%TZ)" | tee "$log"
    if ! OE3D_CRASH_KILLS=$kills OE3D_CRASH_SEED=$round "$program" \
        --gtest_filter='KilledTeach.ReadersMeetOnlyCommittedStatesAndNoErrorButBusy' >> "$log" 2>&1; then
        echo "round $round FAILED: $log" >&2
        exit 1
    fi
    grep '\[ crash    \] readers: .* acknowledged' "$log" | tail -1
    echo "finished $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)" >> "$log"
    round=$((round + 1))
done
