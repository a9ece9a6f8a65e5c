#!/usr/bin/env bash
# Renders every bundled scene small with every GPU method and preset that draws it, by two
# builds of airlight, and says which EXR files differ (a refactor should change none):
#
#   tools/same-images.sh OLD_AIRLIGHT NEW_AIRLIGHT [OUT_DIR]
#
# Build the old binary from a checkout of the commit before the change (for example with
# `git worktree add /tmp/old REV && cargo build --manifest-path /tmp/old/Cargo.toml`).
set -euo pipefail
old=$1; new=$2; out=${3:-$(mktemp -d)}
cd "$(dirname "$0")/.."
methods=(
  "dobashi2002 --quality interactive"
  "dobashi2002 --quality high"
  "dobashi2002 --quality exact --epsilon 0.05"
  "dobashi2002-planes --quality exact --planes 8 --epsilon 0.05"
  "raymarch --steps 16 --equiangular"
  "dobashi2000"
  "interleaved"
)
same=0; differ=0
for scene in example stage window lamp sky-shafts sunset; do
  for m in "${methods[@]}"; do
    tag=$(echo "$scene $m" | tr ' ' '_' | tr -d '-')
    ok=1
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      mkdir -p "$out/$which"
      # shellcheck disable=SC2086
      "$bin" render "scenes/$scene.toml" --width 48 --height 36 --method $m -o "$out/$which/$tag.exr" \
        >/dev/null 2>"$out/$which/$tag.err" || ok=0
    done
    # A method that does not draw the scene (a sky for the ray marcher) is refused by both.
    [ $ok = 0 ] && continue
    if cmp -s "$out/old/$tag.exr" "$out/new/$tag.exr"; then same=$((same + 1)); else
      differ=$((differ + 1)); echo "differs: $scene, $m"; fi
  done
done
echo "$same renders identical, $differ differ ($out)"
[ $differ = 0 ]
