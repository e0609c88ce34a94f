#!/usr/bin/env bash
# Figures of the dem stage (make figures):
#   figures/figS3.png        SI Fig. S3 from models/dem/figS3.scene (minutes)
#   figures/dem-tradeoff.png the time step / stiffness trade-off (src/dem/tradeoff.sh, minutes)
# Usage: figures.sh VFB BUILD_DIR [figS3|tradeoff|all]
set -u
VFB=$1; B=$2/dem-figures; WHAT=${3:-all}
mkdir -p "$B" figures

if [ "$WHAT" = all ] || [ "$WHAT" = figS3 ]; then
  $VFB run --force models/dem/figS3.scene --out "$B/figS3" --quiet || exit 1
  $VFB dem-figure "$B/figS3" || exit 1
  cp "$B/figS3/figS3.png" "$B/figS3/figS3.gp" "$B/figS3"/figS3_*.dat figures/
  cp "$B/figS3/series.dat" figures/figS3_series.dat
  sed -i "s|'series.dat'|'figS3_series.dat'|" figures/figS3.gp
fi

if [ "$WHAT" = all ] || [ "$WHAT" = tradeoff ]; then
  bash src/dem/tradeoff.sh "$VFB" "$B/tradeoff" || exit 1
  cp "$B/tradeoff/dem-tradeoff.png" "$B/tradeoff/dem-tradeoff.gp" "$B/tradeoff/dem-tradeoff.dat" figures/
fi
echo "dem figures written to figures/"
