#!/bin/sh
# CTest: `autorvo run --frames DIR --video FILE.mp4` writes an MP4 that decodes (ffprobe) to as
# many frames as the PNGs rendered, at the requested size. Exit 77 (CTest skip) without
# ffmpeg/ffprobe (Debian package 'ffmpeg') or without an OSMesa context.
set -eu
CLI=$1
SCENE=$2
OUT=$3
for tool in ffmpeg ffprobe; do
  if ! command -v $tool >/dev/null 2>&1; then
    echo "skipped: $tool is not installed (Debian package 'ffmpeg')"
    exit 77
  fi
done
if ! "$CLI" gl-info >/dev/null 2>&1; then
  echo "skipped: no OSMesa context (autorvo gl-info fails)"
  exit 77
fi
rm -rf "$OUT"
mkdir -p "$OUT"
"$CLI" run "$SCENE" --method direct --steps 60 --out "$OUT/run" --quiet \
  --frames "$OUT/frames" --frame-every 6 --size 320x240 --video "$OUT/run.mp4"
pngs=$(ls "$OUT/frames" | grep -c '^frame_.*\.png$')
test "$pngs" -eq 11  # steps 0, 6, ..., 60
probe=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=nb_read_frames,width,height,codec_name -of csv=p=0 "$OUT/run.mp4")
echo "ffprobe: $probe (codec,width,height,frames); PNGs: $pngs"
test "$probe" = "h264,320,240,$pngs"
# No temporaries left beside the video.
test -z "$(ls -A "$OUT" | grep '\.tmp\.' || true)"
echo "video: $pngs frames, 320x240, decoded"
