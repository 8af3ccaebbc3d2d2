#!/bin/sh
# libLLVM 16 or newer for Mitsuba's LLVM variant (the ray-traced Kinect; its tests): nothing
# to do where one is found, else Debian's / Ubuntu's libllvm19 package.
set -eu
for f in /usr/lib/*/libLLVM.so.1[6-9]* /usr/lib/*/libLLVM-1[6-9].so* /usr/lib/*/libLLVM.so.2[0-9]* \
         /usr/lib/llvm-1[6-9]/lib/libLLVM*.so* /opt/homebrew/opt/llvm*/lib/libLLVM.dylib; do
  [ -e "$f" ] && exit 0
done
command -v apt-get >/dev/null || { echo "install libLLVM 16 or newer (e.g. brew install llvm) and set DRJIT_LIBLLVM_PATH to it" >&2; exit 1; }
sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
$sudo apt-get install -y -q libllvm19 >/dev/null 2>&1 || { $sudo apt-get update -q >/dev/null && $sudo apt-get install -y -q libllvm19 >/dev/null; }
