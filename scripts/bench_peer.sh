#!/usr/bin/env bash
# Sets up and runs the Mesa llvmpipe peer (../shared/peers) on meshshot's standard workloads.
#
# In:  nothing but the peer scripts in ../shared/peers (never copied: referenced in place).
# Out: a key=value file (default /tmp/peer_llvmpipe.txt) for `meshshot bench --peer FILE`:
#        <workload>.frame_s    median clear+draw+readback of --frames frames, LP_NUM_THREADS=2
#        <workload>.<key>      every other figure peer_llvmpipe.py printed (load_s, draw_s, ...)
#        <workload>.process_s  median wall clock over PROCESS_RUNS runs of a whole
#                              `python peer_llvmpipe.py FILE --frames 0 --png OUT` process
#                              (start-up + load + one frame + PNG); process_min_s the fastest
#        torus_1m_1core.*      torus 1M at LP_NUM_THREADS=0 under `taskset -c 0` (one core)
#
# Steps: apt-get install of the Mesa EGL/DRI packages (when missing), a venv under /tmp with
# ../shared/peers/requirements.txt, gen_mesh.py for the binary meshes, then the peer per workload.
#
# usage: scripts/bench_peer.sh [OUT_FILE]
#   env: PEERS (peer dir), VENV (/tmp/peer-venv), MESHES (/tmp/meshes), FRAMES (10),
#        PROCESS_RUNS (3), ONLY (substring filter on workload keys), SKIP_SETUP=1 (assume all is installed)
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(dirname "$HERE")
PEERS=${PEERS:-$ROOT/../shared/peers}
PEERS=$(cd "$PEERS" && pwd)
VENV=${VENV:-/tmp/peer-venv}
MESHES=${MESHES:-/tmp/meshes}
FRAMES=${FRAMES:-10}
PROCESS_RUNS=${PROCESS_RUNS:-3}
ONLY=${ONLY:-}
OUT=${1:-/tmp/peer_llvmpipe.txt}
PY="$VENV/bin/python"

log() { echo "[bench_peer] $*" >&2; }

setup() {
    local pkgs=(libegl-mesa0 libgl1-mesa-dri libegl1)
    if ! dpkg -s "${pkgs[@]}" >/dev/null 2>&1; then
        log "installing ${pkgs[*]}"
        apt-get update
        DEBIAN_FRONTEND=noninteractive apt-get install -y "${pkgs[@]}"
    fi
    if ! "$PY" -c 'import numpy, moderngl, glcontext, PIL' >/dev/null 2>&1; then
        log "creating $VENV"
        python3 -m venv "$VENV"
        "$VENV/bin/pip" install --quiet -r "$PEERS/requirements.txt"
    fi
    mkdir -p "$MESHES"
    local s
    for s in 10k 100k 1m 4m; do
        if [ ! -s "$MESHES/torus_${s}_binary.vtk" ]; then
            "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape torus --sizes "$s" --formats binary
        fi
    done
    if [ ! -s "$MESHES/heightfield_1m_binary.vtk" ]; then
        "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape heightfield --sizes 1m --formats binary
    fi
}

export EGL_PLATFORM=surfaceless LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe

# Turns the peer's one line into "<key>.<name>=<value>" lines (numeric figures and the renderer).
emit() {
    local key=$1 line=$2
    echo "$line" | tr ' ' '\n' | grep -E '^[a-z_]+_s=|^covered_px=|^lp_threads=|^tris=' \
        | sed "s/^/$key./"
    echo "$line" | sed -n 's/.*renderer="\([^"]*\)".*/'"$key"'.renderer=\1/p'
}

# run KEY FILE SIZE [single]: timed frames, then PROCESS_RUNS whole processes with PNG output.
run() {
    local key=$1 file=$2 size=$3 mode=${4:-}
    case "$key" in *"$ONLY"*) ;; *) return 0 ;; esac
    local pre=(env LP_NUM_THREADS=2)
    if [ "$mode" = single ]; then pre=(env LP_NUM_THREADS=0 taskset -c 0); fi
    log "$key: $(basename "$file") at ${size}x${size} (${pre[*]})"
    local line
    line=$("${pre[@]}" "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size "$size" --frames "$FRAMES")
    log "  $line"
    emit "$key" "$line" >>"$OUT"
    local png t0 t1 times=()
    png=$(mktemp /tmp/peer_XXXXXX.png)
    for _ in $(seq "$PROCESS_RUNS"); do
        t0=$(date +%s.%N)
        "${pre[@]}" "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size "$size" --frames 0 --png "$png" >/dev/null
        t1=$(date +%s.%N)
        times+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')")
    done
    rm -f "$png"
    # The median of the runs.
    printf '%s\n' "${times[@]}" | sort -g \
        | awk -v k="$key" '{ v[NR] = $1 } END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2;
                                                printf "%s.process_s=%.4f\n%s.process_min_s=%.4f\n", k, m, k, v[1] }' >>"$OUT"
}

if [ "${SKIP_SETUP:-0}" != 1 ]; then setup; fi

{
    echo "# llvmpipe figures from scripts/bench_peer.sh"
    echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
    echo "frames=$FRAMES"
} >"$OUT"

run torus_10k "$MESHES/torus_10k_binary.vtk" 1000
run torus_100k "$MESHES/torus_100k_binary.vtk" 1000
run torus_1m "$MESHES/torus_1m_binary.vtk" 1000
run torus_4m "$MESHES/torus_4m_binary.vtk" 1000
run torus_1m_4000 "$MESHES/torus_1m_binary.vtk" 4000
run heightfield_1m "$MESHES/heightfield_1m_binary.vtk" 1000
run torus_1m_1core "$MESHES/torus_1m_binary.vtk" 1000 single

log "wrote $OUT"
cat "$OUT"
