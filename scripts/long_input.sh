#!/usr/bin/env bash
# Long inputs (issue 11): an hour of video through `geomocap capture` must take no more memory
# than a minute of it (peak RSS within 10 %), at a steady frame rate from start to end.
#
#   scripts/long_input.sh [--build DIR] [--work DIR] [--minutes N] [--size WxH] [--fps N]
#                         [--motion NAME] [--max-ratio R] [--keep]
#
#   --build DIR     the build folder holding src/cli/geomocap (default: build)
#   --work DIR      where the videos and outputs go (default: a new folder under /tmp, removed
#                   at the end unless --keep)
#   --minutes N     the long video's length (default 60); the short one is always 1 minute
#   --size WxH      frame size (default 320x240); --fps N frame rate (default 25): one hour is
#                   90,000 frames
#   --motion NAME   the synthesiser's procedural motion (default walk, as scripts/demo.sh)
#   --max-ratio R   the check: peak RSS of the long run over the short one's (default 1.10)
#
# Nothing is committed or downloaded: the synthesiser renders one cycle of the motion (a
# textured figure in a textured room, the front camera), ffmpeg encodes it as H.264 and loops
# it by stream copy into a 1-minute and an N-minute file (capture decodes every frame all the
# same; at each loop the figure jumps back to its start). Each is captured under
# /usr/bin/time -v into a BVH, a GLB and a report. Prints a Markdown table (frames, wall time,
# frames/s, peak RSS, the ratio) and the long run's frame rate over each tenth of its frames,
# from the progress lines capture writes every 5 s when stderr is not a terminal (timestamped
# here as they arrive). Exit 1 when the ratio exceeds --max-ratio, 2 on a usage error.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build work="" minutes=60 size=320x240 fps=25 motion=walk max_ratio=1.10 keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --minutes) minutes=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --fps) fps=$2; shift 2 ;;
    --motion) motion=$2; shift 2 ;;
    --max-ratio) max_ratio=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "long_input.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
geomocap=$build/src/cli/geomocap
[ -x "$geomocap" ] || { echo "long_input.sh: no $geomocap: build first (cmake --build $build --target geomocap)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "long_input.sh: /usr/bin/time is missing (apt-get install time)" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "long_input.sh: ffmpeg is missing" >&2; exit 2; }
if [ -z "$work" ]; then
  work=$(mktemp -d /tmp/geomocap-long.XXXXXX)
  [ "$keep" = 1 ] || trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"

# One cycle of the motion, then the two looped videos (exact frame counts: no B-frames, so a
# stream copy can stop at any packet).
sample=$work/sample
if [ ! -f "$sample/front/video.avi" ]; then
  "$geomocap" synth --motion "$motion" --view front --size "$size" --fps "$fps" --rgb --video --quiet --out "$sample" >/dev/null
fi
cycle=$work/cycle.mp4
[ -f "$cycle" ] || ffmpeg -nostdin -loglevel error -y -i "$sample/front/video.avi" -c:v libx264 -preset veryfast -crf 20 -bf 0 \
  -pix_fmt yuv420p "$cycle"
short_frames=$((fps * 60))
long_frames=$((fps * 60 * minutes))
for n in "$short_frames" "$long_frames"; do
  [ -f "$work/input_$n.mp4" ] || ffmpeg -nostdin -loglevel error -y -stream_loop -1 -i "$cycle" -c copy -frames:v "$n" "$work/input_$n.mp4"
done

# capture NAME FRAMES: the run's peak RSS (kB), wall time (s) and progress log.
run() {
  local name=$1 n=$2 out=$work/$1
  mkdir -p "$out"
  echo "long_input.sh: capturing $name ($n frames)..." >&2
  set +e
  /usr/bin/time -v -o "$out/time.txt" "$geomocap" capture "$work/input_$n.mp4" --background "$sample/front/background.png" \
    -o "$out/clip.bvh" --glb "$out/clip.glb" --report "$out/report.json" 2>&1 >/dev/null |
    while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done > "$out/progress.log"
  local status=${PIPESTATUS[0]}
  set -e
  if [ "$status" != 0 ]; then
    echo "long_input.sh: capture of $name failed ($status):" >&2
    cut -d' ' -f2- "$out/progress.log" | tail -5 >&2
    exit 1
  fi
}
run short "$short_frames"
run long "$long_frames"

python3 - "$work" "$short_frames" "$long_frames" "$max_ratio" "$minutes" <<'PY'
import re, sys
work, short_n, long_n, max_ratio, minutes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5]

def time_v(name):
    text = open(f"{work}/{name}/time.txt").read()
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text).group(1)
    secs = 0.0
    for part in wall.split(":"):
        secs = secs * 60 + float(part)
    return rss, secs

def progress(name):
    """(time, frames) samples from the timestamped progress lines, and the final line's figures."""
    samples, final = [], None
    for line in open(f"{work}/{name}/progress.log"):
        t, _, text = line.partition(" ")
        m = re.match(r"capture: (\d+)/\d+ frames\s+([\d.]+) fps", text)
        if m:
            samples.append((float(t), int(m.group(1)), float(m.group(2))))
        m = re.match(r"capture: (\d+) frames in ([\d.]+) s", text)
        if m:
            final = (int(m.group(1)), float(m.group(2)), float(t))
    return samples, final

rows = {}
for name, n in (("short", short_n), ("long", long_n)):
    rss, wall = time_v(name)
    samples, final = progress(name)
    frames = final[0] if final else n
    rows[name] = dict(frames=frames, wall=wall, rss=rss, samples=samples, final=final)

ratio = rows["long"]["rss"] / rows["short"]["rss"]
print()
print("| input | frames | wall time | frames/s (wall) | peak RSS |")
print("| --- | ---: | ---: | ---: | ---: |")
for name, label in (("short", "1 minute"), ("long", f"{minutes} minutes")):
    r = rows[name]
    print(f"| {label} | {r['frames']} | {r['wall']:.1f} s | {r['frames'] / r['wall']:.1f} | {r['rss'] / 1024:.1f} MB |")
print(f"\npeak RSS ratio, {minutes} minutes / 1 minute: {ratio:.3f} (limit {max_ratio:.2f})")

# Steadiness: frames/s over each tenth of the long run's frames, between the times those
# frame counts were reached (linear between progress lines; frame 0 at the progress clock's
# start, recovered from the first line's frames and average rate).
s = rows["long"]["samples"]
if len(s) >= 3:
    t0 = s[0][0] - s[0][1] / s[0][2]
    pts = [(t0, 0)] + [(t, n) for t, n, _ in s]
    last = pts[-1][1]
    def at(frames):
        for (ta, na), (tb, nb) in zip(pts, pts[1:]):
            if na <= frames <= nb and nb > na:
                return ta + (tb - ta) * (frames - na) / (nb - na)
        return None
    n = rows["long"]["frames"]
    rates = []
    for d in range(10):
        a, b = d * n // 10, min((d + 1) * n // 10, last)
        ta, tb = at(a), at(b)
        if ta is None or tb is None or tb <= ta:
            continue
        rates.append((d, a, b, (b - a) / (tb - ta)))
    print("\n| tenth of the long run | frames | frames/s |")
    print("| --- | --- | ---: |")
    for d, a, b, r in rates:
        print(f"| {d + 1} | {a}-{b} | {r:.1f} |")
    if rates:
        values = [r for *_, r in rates]
        mean = sum(values) / len(values)
        print(f"\nframes/s by tenth: min {min(values):.1f}, max {max(values):.1f}, mean {mean:.1f} "
              f"(spread {100 * (max(values) - min(values)) / mean:.1f} % of the mean)")
        final = rows["long"]["final"]
        if final:
            # The final line comes once the outputs are written: its time less the last
            # progress line's, less the frames left at the last tenth's rate.
            tail = final[2] - pts[-1][0] - (n - last) / values[-1]
            print(f"after the last frame (clean-up, writing the outputs): about {max(tail, 0):.1f} s")
else:
    print("\n(too few progress lines in the long run to judge its steadiness)")
sys.exit(1 if ratio > max_ratio else 0)
PY
