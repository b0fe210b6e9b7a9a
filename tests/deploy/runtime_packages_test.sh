#!/usr/bin/env bash
# Checks that the image's package list (docker/runtime-packages) installs
# every library the given binaries load directly, and only real packages:
# each listed one is installed here, where the binaries were built.
# Usage: runtime_packages_test.sh PACKAGE_LIST BINARY...
set -euo pipefail
list=$1
shift
mapfile -t listed < <(grep -v -e '^#' -e '^$' "$list")
failed=0
for package in "${listed[@]}"; do
  if [[ $(dpkg-query -W -f='${Status}' "$package" 2>/dev/null) != "install ok installed" ]]; then
    echo "$list: $package is not a package installed here" >&2
    failed=1
  fi
done
# The package owning a library file; Debian's merged /usr registers some
# under /lib and some under /usr/lib. (Every pipe below reads its input to
# the end: a reader that stops early fails the writer under pipefail.)
owner() {
  local path=$1
  dpkg-query -S "$path" 2>/dev/null || dpkg-query -S "${path#/usr}" 2>/dev/null ||
    dpkg-query -S "/usr$path" 2>/dev/null || true
}
for binary in "$@"; do
  # Where the loader finds each library for this binary's architecture.
  resolved=$(ldd "$binary")
  for library in $(objdump -p "$binary" | awk '/NEEDED/ {print $2}'); do
    # "NAME => PATH (ADDRESS)", or "PATH (ADDRESS)" for the loader itself
    # (which provides __tls_get_addr to position-independent code that keeps
    # thread-local variables).
    path=$(awk -v name="$library" '
      $1 == name && $2 == "=>" {print $3}
      $2 != "=>" && substr($1, length($1) - length(name)) == "/" name {print $1}' <<<"$resolved")
    if [[ -z $path ]]; then
      echo "$binary: the loader finds no $library" >&2
      failed=1
      continue
    fi
    package=$(owner "$(readlink -f "$path")" | awk -F: 'NR == 1 {print $1}')
    if [[ ! " ${listed[*]} " == *" $package "* ]]; then
      echo "$binary loads $library, from ${package:-no package}, which $list does not list" >&2
      failed=1
    fi
  done
done
[[ $failed -eq 0 ]] && echo "runtime packages: ${#listed[@]} listed, every library of $# binaries covered"
exit $failed
