#!/usr/bin/env bash
# Writes the image fuzz target's seeds (tests/fuzz/seeds/image/): one 16 x 12 crop of an example
# view in each format io::readImage reads (PNG, JPEG, TIFF, OpenEXR, Radiance HDR, BMP, PNM) and
# in the pixel layouts ImageMagick writes for them. Run by hand when the seeds should change; the
# files are committed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/tests/fuzz/seeds/image"
mkdir -p "$out"
src="$(mktemp --suffix=.png)"
trap 'rm -f "$src"' EXIT
rm -f "$out"/*
# The fish's eye region, with an alpha ramp so that alpha paths are exercised.
convert "$root/examples/fish-views/front.png" -crop 96x72+300+200 -resize 16x12\! \
  \( -size 16x12 gradient:white-gray40 \) -alpha off -compose copy_opacity -composite \
  -strip "$src"
w() { convert "$src" "$@"; }
w -alpha off -depth 8 PNG24:"$out/rgb8.png"
w -depth 8 PNG32:"$out/rgba8.png"
w -colorspace gray -alpha off -depth 8 PNG8:"$out/grey8.png"
w -colorspace gray -depth 8 "$out/greyalpha8.png"
w -alpha off -colors 16 PNG8:"$out/palette.png"
w -depth 16 PNG64:"$out/rgba16.png"
w -alpha off -interlace PNG PNG24:"$out/interlaced.png"
w -alpha off -quality 80 "$out/baseline.jpg"
w -alpha off -quality 60 -interlace JPEG "$out/progressive.jpg"
w -colorspace gray -alpha off -quality 90 "$out/grey.jpg"
w -alpha off -sampling-factor 4:4:4 -quality 95 "$out/full-chroma.jpg"
w "$out/rgba.exr"
w -alpha off -depth 8 -compress lzw "$out/rgb8-lzw.tif"
w -depth 16 -compress zip "$out/rgba16-zip.tif"
w -alpha off -define quantum:format=floating-point -depth 32 "$out/float.tif"
w -alpha off -define tiff:tile-geometry=16x16 "$out/tiled.tif"
w -alpha off "$out/rgbe.hdr"
w -alpha off "$out/rgb.bmp"
w -type TrueColorAlpha BMP:"$out/rgba.bmp"
w -alpha off -colors 16 -compress rle BMP3:"$out/rle.bmp"
w -alpha off "$out/rgb.ppm"
w -alpha off -compress none "$out/plain.ppm"
w -colorspace gray -alpha off "$out/grey.pgm"
w -colorspace gray -alpha off -threshold 50% "$out/bits.pbm"
w -alpha off "$out/float.pfm"
ls -l "$out"
