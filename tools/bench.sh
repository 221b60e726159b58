#!/usr/bin/env bash
# tools/bench.sh: the one end-to-end benchmark report of issue 9.
#   tools/bench.sh [BUILD_DIR] [OUT_DIR]      (defaults: build-perf, BUILD_DIR/bench-report)
# Makes a 640x480, 300-frame Y4M clip (a slow pan over the astronaut photo, ffmpeg), runs
# the run loop of `myoface run` (bench_run_clip) on it single-threaded, with --threads 2,
# and with --threads 2 --detect-ahead off, BENCH_RUNS times each, interleaved (default 5;
# the tables take each case's median run, the threads ratio is the median of the paired runs),
# streaming all three UDP protocols to a loopback port, and the naive dlib pipeline
# (bench_naive_dlib: HOG face detection + shape prediction on every frame, no tracking); then the component benchmarks
# (bench_solver, bench_deform, bench_sinks) for the per-stage rows and the baselines.
# Prints a Markdown table and writes OUT_DIR/bench.json. Peak RSS from /usr/bin/time -v.
# The machine may be shared: compare ratios and CPU times, not one run's wall time.
set -euo pipefail
BUILD=${1:-build-perf}
OUT=${2:-$BUILD/bench-report}
mkdir -p "$OUT"
# The run loop of `myoface run` (tools/run) driven by tests/bench/run_clip.cpp.
RUNCLIP=$BUILD/tests/bench/bench_run_clip
[ -x "$RUNCLIP" ] || { echo "bench.sh: $RUNCLIP not built (ninja -C $BUILD bench_run_clip)" >&2; exit 1; }
ASTRONAUT=/usr/lib/python3/dist-packages/skimage/data/astronaut.png
CLIP=$OUT/astronaut_pan_640x480.y4m
if [ ! -s "$CLIP" ]; then
  # 512x512 photo scaled to 800 wide, 640x480 window panning ~0.5 px per frame (300 frames).
  ffmpeg -loglevel error -y -loop 1 -i "$ASTRONAUT" -frames:v 300 \
    -vf "scale=800:800,crop=640:480:'n*160/300':'40+n*0.2',format=yuv420p" \
    -r 30 "$CLIP"
fi
PORT=${MYOFACE_BENCH_PORT:-39539}

run_case() {  # name, extra args...
  local name=$1; shift
  # shellcheck disable=SC2086
  /usr/bin/time -v "$RUNCLIP" --input "$CLIP" --udp-port "$PORT" "$@" \
    >"$OUT/$name.summary" 2>"$OUT/$name.time" || { cat "$OUT/$name.time" >&2; exit 1; }
}
RUNS=${BENCH_RUNS:-5}
for i in $(seq 1 "$RUNS"); do
  run_case "ours_t1_$i" --threads 1
  run_case "ours_t2_$i" --threads 2
  run_case "ours_t2n_$i" --threads 2 --detect-ahead 0
done
NAIVE=$BUILD/tests/bench/bench_naive_dlib
if [ -x "$NAIVE" ]; then
  /usr/bin/time -v "$NAIVE" "$CLIP" >"$OUT/naive.summary" 2>"$OUT/naive.time"
else
  echo "bench.sh: $NAIVE not built (dlib absent?); no naive baseline" >&2
fi

BENCH_MIN_TIME=${BENCH_MIN_TIME:-0.2}
# Component benchmarks come from BUILD, else from the first of $BENCH_FALLBACK_BUILDS
# (space-separated build dirs) that has them; the binary used is recorded in the JSON.
bench() {  # binary, filter, json
  local bin=$BUILD/$1 d
  for d in ${BENCH_FALLBACK_BUILDS:-}; do
    [ -x "$bin" ] || bin=$d/$1
  done
  echo "$bin" >"$OUT/$3.bin"
  if [ -x "$bin" ]; then
    "$bin" --benchmark_filter="$2" --benchmark_min_time="${BENCH_MIN_TIME}" \
      --benchmark_format=json >"$OUT/$3" 2>/dev/null || echo '{}' >"$OUT/$3"
  else
    echo "bench.sh: $bin not built; its rows are missing" >&2
    echo '{}' >"$OUT/$3"
  fi
}
bench tests/solver/bench_solver 'BM_SolveFrame_DefaultRig_Smoothed|BM_SolveFrame_Lsq_Smoothed|BM_ContractionStep' solver.json
bench tests/runtime/bench_deform 'BM_Default_Tables|BM_Default_Direct' deform.json
bench tests/sinks/bench_sinks 'BM_Encode/(myoface|vmc|openseeface)$|BM_UdpSendLoopback' sinks.json

COMMIT=$(git -C "$(dirname "$0")/.." rev-parse --short HEAD 2>/dev/null || echo unknown)
DIRTY=$(git -C "$(dirname "$0")/.." status --porcelain --untracked-files=no 2>/dev/null | head -c1 | wc -c)
COMPILER=$(grep -E '^CMAKE_CXX_COMPILER:' "$BUILD/CMakeCache.txt" | cut -d= -f2)
FLAGS="$(grep -E '^CMAKE_BUILD_TYPE:' "$BUILD/CMakeCache.txt" | cut -d= -f2) $(grep -E '^CMAKE_CXX_FLAGS_RELEASE:' "$BUILD/CMakeCache.txt" | cut -d= -f2)"
python3 - "$OUT" "$COMMIT" "$DIRTY" "$COMPILER" "$FLAGS" "$RUNS" <<'PY'
import json, os, platform, re, statistics, subprocess, sys
out, commit, dirty, compiler, flags, nruns = sys.argv[1:7]
nruns = int(nruns)
def summary(name):
    text = open(os.path.join(out, name + ".summary")).read()
    tim = open(os.path.join(out, name + ".time")).read()
    m = re.search(r"summary: (\d+) frames in ([\d.]+) s \(([\d.]+) fps\), face found on (\d+) \((\d+) tracked\)", text)
    stages = {k: (float(a), float(b)) for k, a, b in
              re.findall(r"(\w+) ([\d.]+) \(p99 ([\d.]+)\)", text.split("latency per frame (ms):")[1].split("\n")[0])}
    user = float(re.search(r"User time \(seconds\): ([\d.]+)", tim).group(1))
    syst = float(re.search(r"System time \(seconds\): ([\d.]+)", tim).group(1))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", tim).group(1))
    frames = int(m.group(1))
    cpu = re.search(r"run cpu: ([\d.]+) s", text)
    lat = re.search(r"latency capture -> packet sent \(ms\): median ([\d.]+), p99 ([\d.]+)", text)
    return {"frames": frames, "wall_s": float(m.group(2)), "fps_wall": float(m.group(3)),
            "faces": int(m.group(4)), "tracked": int(m.group(5)),
            "process_cpu_s": user + syst, "cpu_s": float(cpu.group(1)),
            "fps_cpu": frames / max(1e-9, float(cpu.group(1))),
            "peak_rss_kb": rss, "stages_ms": stages,
            "latency_ms": [float(lat.group(1)), float(lat.group(2))] if lat else None}
def gbench(fname):
    d = json.load(open(os.path.join(out, fname)))
    used_bins[fname] = open(os.path.join(out, fname + ".bin")).read().strip()
    r = {}
    for b in d.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration": continue
        unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b.get("time_unit", "ns")]
        r[b["name"]] = {"cpu_us": b["cpu_time"] * unit, "real_us": b["real_time"] * unit,
                        **{k: v for k, v in b.items() if k not in ("name", "run_name", "run_type", "repetitions",
                           "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
                           "family_index", "per_family_instance_index", "aggregate_name")}}
    return r
used_bins = {}
# Each case ran nruns times, interleaved: the table shows its median run (by wall fps);
# the threads ratio is the median of the per-round ratios (rounds share the VM's mood).
every = {k: [summary(f"{k}_{i}") for i in range(1, nruns + 1)] for k in ("ours_t1", "ours_t2", "ours_t2n")}
def median_run(rs):
    return sorted(rs, key=lambda r: r["fps_wall"])[(len(rs) - 1) // 2]
runs = {k: median_run(v) for k, v in every.items()}
for k, v in every.items(): runs[k]["fps_wall_all_runs"] = [r["fps_wall"] for r in v]
paired = {k: [a["fps_wall"] / b["fps_wall"] for a, b in zip(every[k], every["ours_t1"])] for k in ("ours_t2", "ours_t2n")}
def naive():
    p = os.path.join(out, "naive.summary")
    if not os.path.exists(p): return None
    m = re.search(r"naive: (\d+) frames, face found on (\d+), loop cpu ([\d.]+) s", open(p).read())
    tim = open(os.path.join(out, "naive.time")).read()
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", tim).group(1))
    n, cpu = int(m.group(1)), float(m.group(3))
    return {"frames": n, "faces": int(m.group(2)), "cpu_s": cpu, "fps_cpu": n / max(1e-9, cpu),
            "peak_rss_kb": rss}
nv = naive()
solver, deform, sinks = gbench("solver.json"), gbench("deform.json"), gbench("sinks.json")
def find(d, prefix):
    for k, v in d.items():
        if k.startswith(prefix): return v["cpu_us"]
    return None
# The budget is on the default rig (what `myoface run` solves); the synthetic face's row
# is printed beside it (issue 4's own benchmark).
solve_us = find(solver, "BM_SolveFrame_DefaultRig_Smoothed")
solve_synth_us = find(solver, "BM_SolveFrame_Lsq_Smoothed")
deform_us = find(deform, "BM_Default_Tables")
direct_us = find(deform, "BM_Default_Direct")
fixed_us = find(solver, "BM_ContractionStep_FixedSizeBoxQp")
generic_us = find(solver, "BM_ContractionStep_GenericQrClamp")
enc = {p: find(sinks, "BM_Encode/" + p) for p in ("myoface", "vmc", "openseeface")}
udp = {k.split("/")[-1]: v["cpu_us"] for k, v in sinks.items() if k.startswith("BM_UdpSendLoopback")}
def ratio(a, b): return None if not a or not b else a / b
t1 = runs["ours_t1"]
budget = None if None in (solve_us, deform_us, *enc.values()) else solve_us + deform_us + sum(enc.values())
report = {
    "machine": {"host": platform.node(), "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine()),
                "cores": os.cpu_count(), "load_avg_1m": os.getloadavg()[0], "kernel": platform.release()},
    "compiler": compiler, "flags": flags.strip(), "commit": commit + ("+dirty" if dirty != "0" else ""),
    "component_binaries": used_bins,
    "clip": "astronaut pan 640x480, 300 frames, Y4M", "runs": runs, "naive_dlib": nv,
    "components_cpu_us": {"solve": solve_us, "solve_synthetic": solve_synth_us, "deform_tables": deform_us, "deform_direct": direct_us,
                          "encode": enc, "udp_send_by_bytes": udp,
                          "contraction_step_fixed": fixed_us, "contraction_step_generic_qr": generic_us},
    "targets": {"solve_deform_encode3_us": budget, "target_us": 50,
                "fps_cpu_t1": t1["fps_cpu"], "target_fps": 200},
    "baselines": {"naive_dlib_over_ours_cpu": ratio(nv["cpu_s"], t1["cpu_s"]) if nv else None, "target_naive": 5,
                  "direct_over_tables": ratio(direct_us, deform_us), "target_tables": 20,
                  "generic_qr_over_bounded": ratio(generic_us, fixed_us),
                  "threads2_over_threads1_fps_wall": statistics.median(paired["ours_t2"]),
                  "threads2_over_threads1_each_round": paired["ours_t2"],
                  "threads2_no_detect_ahead_over_threads1_fps_wall": statistics.median(paired["ours_t2n"]),
                  "threads2_no_detect_ahead_each_round": paired["ours_t2n"]},
}
json.dump(report, open(os.path.join(out, "bench.json"), "w"), indent=2)
f = lambda x, d=3: "n/a" if x is None else f"{x:.{d}f}"
m = report["machine"]
print(f"machine: {m['cpu']}, {m['cores']} cores, load {m['load_avg_1m']:.2f}; compiler {compiler}; flags {report['flags']}; commit {report['commit']}")
print()
print("| stage (myoface run, clip, threads 1) | median ms | p99 ms | allocations / frame |")
print("|---|---|---|---|")
names = {"read": "frame read/convert (Y4M)", "landmarks": "landmarks (dlib detect on re-detect frames, tracking otherwise)",
         "solve": "pose + contraction solve", "deform": "deformation", "sinks": "3 encoders + UDP send + files", "total": "capture -> packet sent"}
for k, label in names.items():
    a, b = t1["stages_ms"].get(k, (None, None))
    alloc = {"solve": "0 (test_run_loop, test_run_pipeline)", "deform": "0 (same tests)",
             "sinks": "0 (same tests)", "read": "0 (test_y4m_source)",
             "landmarks": "tracked 0; full detection 163, inside dlib (test_dlib_detector)",
             "total": "0 outside dlib"}[k]
    print(f"| {label} | {f(a)} | {f(b)} | {alloc} |")
print()
print("| component (Google Benchmark, CPU time) | µs / frame |")
print("|---|---|")
print(f"| solve, default rig (bounded LSQ, smoothed) | {f(solve_us, 2)} |")
print(f"| (solve, synthetic test face: issue 4's benchmark) | {f(solve_synth_us, 2)} |")
print(f"| deform, tables (default rig) | {f(deform_us, 2)} |")
for p, v in enc.items(): print(f"| encode {p} | {f(v, 2)} |")
for n, v in udp.items(): print(f"| UDP send {n} B (loopback) | {f(v, 2)} |")
print(f"| **solve + deform + 3 encoders** (target < 50) | **{f(budget, 2)}** |")
print()
print(f"| end to end (clip, 300 frames; median of {nruns} runs) | faces (tracked) | wall fps (each run) | CPU-time fps | loop CPU s | peak RSS MB | latency median / p99 ms |")
print("|---|---|---|---|---|---|---|")
for k, label in (("ours_t1", "ours, threads 1"), ("ours_t2", "ours, threads 2 (detect-ahead)"),
                 ("ours_t2n", "ours, threads 2, --detect-ahead off")):
    r = runs[k]; l = r["latency_ms"] or [None, None]
    each = ", ".join(f"{x:.0f}" for x in r["fps_wall_all_runs"])
    print(f"| {label} | {r['faces']} ({r['tracked']}) | {f(r['fps_wall'],1)} ({each}) | {f(r['fps_cpu'],1)} | {f(r['cpu_s'],2)} | {r['peak_rss_kb']/1024:.1f} | {f(l[0])} / {f(l[1])} |")
if nv:
    print(f"| naive dlib (detect + predict every frame, landmarks only) | {nv['faces']} (0) | | {f(nv['fps_cpu'],1)} | {f(nv['cpu_s'],2)} | {nv['peak_rss_kb']/1024:.1f} | |")
print()
b = report["baselines"]
print("| baseline ratio | measured | target |")
print("|---|---|---|")
print(f"| naive dlib / ours, CPU time per clip | {f(b['naive_dlib_over_ours_cpu'],1)}x | >= 5x |")
print(f"| direct muscle evaluation / tables, default rig | {f(b['direct_over_tables'],1)}x | >= 20x |")
ga = solver.get("BM_ContractionStep_GenericQrClamp", {}).get("allocs_per_frame")
fa = solver.get("BM_ContractionStep_FixedSizeBoxQp", {}).get("allocs_per_frame")
print(f"| generic MatrixXf + ColPivHouseholderQR + clamp / bounded solver step, CPU time | {f(b['generic_qr_over_bounded'],1)}x (allocations {f(ga,0)} vs {f(fa,0)}) | faster, 0 allocations |")
each = lambda xs: ", ".join(f"{x:.2f}" for x in xs)
print(f"| threads 2 / threads 1, wall fps (median of the rounds: {each(b['threads2_over_threads1_each_round'])}) | {f(b['threads2_over_threads1_fps_wall'],2)}x | > 1 |")
print(f"| (threads 2 without detect-ahead / threads 1: {each(b['threads2_no_detect_ahead_each_round'])}) | {f(b['threads2_no_detect_ahead_over_threads1_fps_wall'],2)}x | |")
print()
print(f"JSON: {os.path.join(out, 'bench.json')}")
PY
