#!/usr/bin/env bash
# Installs what firmware/check.sh needs, from Debian's packages (apt-get, as root or with
# sudo): rustup ships no thumbv7em standard library here, so the image is built by Debian's
# rustc/cargo 1.96 (rustc-web, cargo-web) from the library sources (rust-web-src) with
# -Zbuild-std and linked by rust-lld (rust-web-llvm links it to lld-22's binary but does not
# depend on it); it runs under qemu-system-arm and is measured with arm-none-eabi binutils
# (and python3, firmware/flash.py).
set -euo pipefail
packages=(rustc-web cargo-web rust-web-src rust-web-llvm lld-22 qemu-system-arm binutils-arm-none-eabi python3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "firmware toolchain: all installed"; exit 0; }
echo "installing ${missing[*]} (apt-get)"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo=sudo
$sudo apt-get update -qq
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
