#!/bin/sh
# Print the path of a Python >= 3.12 interpreter, or fail with a clear message.
ok() { "$1" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' 2>/dev/null; }
for cand in "${PYTHON:-}" python3.12 python3.13 python3; do
  [ -n "$cand" ] || continue
  p=$(command -v "$cand" 2>/dev/null) || continue
  # pyenv shims exist for every version; ask the shim for a real interpreter
  if ok "$p"; then "$p" -c 'import sys; print(sys.executable)'; exit 0; fi
done
if command -v pyenv >/dev/null 2>&1; then
  root=$(pyenv root)
  for v in $(ls "$root/versions" 2>/dev/null | sort -V); do
    p="$root/versions/$v/bin/python3"
    if [ -x "$p" ] && ok "$p"; then echo "$p"; exit 0; fi
  done
fi
echo "error: no Python 3.12 or newer found. Install one (e.g. 'pyenv install 3.12') or run 'make install PYTHON=/path/to/python3.12'." >&2
exit 1
