#!/usr/bin/env bash
# The main job on the bundled sample: installs what it needs, builds, renders a short video of
# a person (our synthesiser: a textured figure walking in a textured room, seen by a frontal
# and a lateral camera; nothing is downloaded), and captures it: video -> BVH, GLB, FBX and
# Collada (one skeleton), with an overlay video, a contact sheet, a per-frame report and the
# per-joint confidence, then checks the BVH and the GLB. Everything goes to out/demo/.
#   scripts/demo.sh [extra geomocap capture options, e.g. --target unity]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)" --target geomocap
geomocap=build/src/cli/geomocap
mkdir -p out/demo
sample=out/demo/sample
if [ ! -f "$sample/sequence.json" ]; then
  "$geomocap" synth --motion walk --view both --size 640x480 --frames 90 --rgb --video --out "$sample"
fi
"$geomocap" capture "$sample/front/video.avi" --side "$sample/side/video.avi" \
  --background "$sample/front/background.png" --side-background "$sample/side/background.png" \
  -o out/demo/clip.bvh --glb out/demo/clip.glb --fbx out/demo/clip.fbx --dae out/demo/clip.dae \
  --overlay out/demo/overlay.mp4 \
  --contact-sheet out/demo/contact_sheet.png --report out/demo/report.json \
  --confidence out/demo/clip.confidence.csv "$@"
"$geomocap" check out/demo/clip.bvh
"$geomocap" check out/demo/clip.glb
cat <<'TEXT'

demo: the input: out/demo/sample/front/video.avi and side/video.avi (rendered; a real video works the
      same: geomocap capture VIDEO -o clip.bvh --glb clip.glb, with --background PLATE.png or
      --background-frames N when the first frames show the empty scene)
demo: look at out/demo/overlay.mp4 and out/demo/contact_sheet.png: the outline, the labelled head,
      hands and feet, and the fitted skeleton over every frame
demo: the clip: out/demo/clip.bvh (Blender: File > Import > Motion Capture (.bvh), default settings),
      out/demo/clip.glb, a skinned body that plays in any glTF viewer, and the same body and clip
      as out/demo/clip.fbx (binary FBX 7.4: Blender, Unity, Unreal, three.js) and out/demo/clip.dae
      (Collada); one skeleton in all four (docs/EXPORT.md); to watch it here:
        build/src/cli/geomocap view out/demo/clip.glb
demo: out/demo/report.json flags every frame where the silhouette was lost or merged or an
      extremity was not seen; out/demo/clip.confidence.csv holds the per-joint confidence
TEXT
