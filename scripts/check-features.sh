#!/usr/bin/env sh
# The wheel (maturin builds driftpy alone) and `cargo test --workspace` share every compiled
# dependency only if each crate in driftpy's tree has the same features as in the workspace's
# (crates/workspace-hack/Cargo.toml). Prints the crates that differ and fails, or nothing.
set -eu
cd "$(dirname "$0")/.."
py=$(mktemp) ws=$(mktemp)
trap 'rm -f "$py" "$ws"' EXIT
cargo tree -q -p driftpy -e normal,build -f '{p} [{f}]' --prefix none | sed 's/ (\*)//' | sort -u > "$py"
cargo tree -q --workspace -e normal,build,dev -f '{p} [{f}]' --prefix none | sed 's/ (\*)//' | sort -u > "$ws"
diff=$(comm -23 "$py" "$ws")
if [ -n "$diff" ]; then
  echo "driftpy's build would compile these with other features than the workspace's:" >&2
  echo "$diff" | sed 's/^/  /' >&2
  echo "add them with the workspace's features to crates/workspace-hack/Cargo.toml:" >&2
  for c in $(echo "$diff" | awk '{print $1}'); do grep "^$c v" "$ws" | sed 's/^/  /' >&2; done
  exit 1
fi
