#!/usr/bin/env bash
# A newer lavapipe beside the system's, without installing it: Mesa 25 from Debian 12's
# backports, unpacked under a folder of its own, for the measurements Mesa 22.3's lavapipe
# cannot run (it crashes compiling Bevy's Atmosphere shaders: docs/results.md, "airlight in
# Bevy"). Prints the two variables that select it; nothing else on the machine changes.
#
#   eval "$(tools/mesa-backports.sh /tmp/mesa25)"
#   cargo run -p airlight-bevy --example sky_side_by_side -- --frames 5
set -euo pipefail
dir="${1:-/tmp/mesa25}"
mkdir -p "$dir/lists/partial" "$dir/debs"
echo "deb http://deb.debian.org/debian bookworm-backports main" > "$dir/sources.list"
apt=(-o "Dir::State::Lists=$dir/lists" -o "Dir::Etc::sourcelist=$dir/sources.list" -o "Dir::Etc::sourceparts=-")
apt-get "${apt[@]}" update -qq >&2
# The driver and the newer libdrm it links (its other libraries are Debian 12's own).
(cd "$dir/debs" && apt-get "${apt[@]}" download -qq \
    mesa-vulkan-drivers/bookworm-backports libdrm2/bookworm-backports libdrm-amdgpu1/bookworm-backports >&2)
for d in "$dir"/debs/*.deb; do dpkg-deb -x "$d" "$dir/root"; done
lib="$dir/root/usr/lib/x86_64-linux-gnu"
printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "%s/libvulkan_lvp.so", "api_version": "1.4.305"}}\n' \
    "$lib" > "$dir/lvp_icd.json"
echo "export VK_ICD_FILENAMES=$dir/lvp_icd.json LD_LIBRARY_PATH=$lib"
