#!/usr/bin/env bash
# Behaviour check for refactors: runs two urkin binaries on every example plan (all strategies,
# all formats), the UR5e sweep and the default report, then compares every output byte for byte.
# Usage: benches/same-outputs.sh OLD_URKIN NEW_URKIN   (exit 0 only when nothing differs)
set -uo pipefail
if [ $# -ne 2 ]; then
    echo "usage: $0 OLD_URKIN NEW_URKIN" >&2
    exit 2
fi
old=$(realpath "$1") new=$(realpath "$2")
cd "$(dirname "$0")/.."
work=$(mktemp -d)

run() { # binary output-directory
    local bin=$1 out=$2
    mkdir -p "$out"
    for path in experiments/plan-*.toml; do
        local name
        name=$(basename "$path" .toml)
        for strategy in alg1 alg2 optimal; do
            for format in csv parquet mcap script; do
                local stem=$out/$name-$strategy.$format
                "$bin" plan "$path" --strategy $strategy --allow-jumps --out "$stem" > "$stem.stdout" 2>&1
                echo "exit $?" >> "$stem.stdout"
            done
        done
    done
    "$bin" sweep experiments/sweep-ur5e.toml --out "$out/sweep" > "$out/sweep.stdout" 2>&1
    "$bin" report --out "$out/report" > "$out/report.stdout" 2>&1
}
run "$old" "$work/old"
run "$new" "$work/new"

cd "$work"
status=0
# Files that record wall-clock times are compared with those lines removed.
timed='run\.json$|manifest\.json$|index\.md$|index\.html$|summary\.md$|\.stdout$'
untimed() {
    sed -E "s#$work/(old|new)#OUT#g; s/ in [0-9.]+ m?s([.:])/\1/" "$1" |
        grep -Ev '\| [0-9.]+ \|$|<td>[0-9.]+</td></tr>$|[0-9] ms\b|"(elapsed|seconds|wall)[a-z_]*":|generated'
}
while IFS= read -r file; do
    if [ ! -f "new/$file" ]; then
        echo "missing in new: $file"; status=1
    elif [[ $file =~ $timed ]]; then
        cmp -s <(untimed "old/$file") <(untimed "new/$file") || { echo "differs (timings removed): $file"; status=1; }
    else
        cmp -s "old/$file" "new/$file" || { echo "differs: $file"; status=1; }
    fi
done < <(cd old && find . -type f | sort)
extra=$(comm -13 <(cd old && find . -type f | sort) <(cd new && find . -type f | sort))
[ -n "$extra" ] && { echo "only in new:"; echo "$extra"; status=1; }
echo "$(cd old && find . -type f | wc -l) files compared in $work: $([ $status = 0 ] && echo identical || echo DIFFERENT)"
exit $status
