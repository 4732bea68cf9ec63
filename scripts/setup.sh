#!/usr/bin/env bash
# Make .venv with the pinned environment and install the four packages into it.
# Idempotent: does nothing (well under a second) when the venv is up to date.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${USVUAV_VENV:-$root/.venv}"
python="${PYTHON:-python3}"

stamp_of() {  # hash of everything an install depends on
  (cd "$root" && cat requirements.txt && find src config -type f \( -name '*.py' -o -name '*.xml' -o -name '*.cfg' -o -name '*.yaml' -o -path '*/resource/*' \) -print0 | sort -z | xargs -0 sha1sum) | sha1sum | cut -d' ' -f1
}
want="$(stamp_of)"
up_to_date() { [ -f "$venv/.usvuav-stamp" ] && [ "$(cat "$venv/.usvuav-stamp")" = "$want" ]; }
if up_to_date; then
  exit 0
fi
# one setup at a time (parallel tests each start run.sh): the others wait, then find it done
mkdir -p "$venv"
exec 9>"$venv/.usvuav-setup.lock"
flock 9
if up_to_date; then  # (another setup did it while this one waited)
  exit 0
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating $venv" >&2
  "$python" -m venv "$venv"
fi
req_stamp="$(sha1sum "$root/requirements.txt" | cut -d' ' -f1)"
if [ ! -f "$venv/.usvuav-req" ] || [ "$(cat "$venv/.usvuav-req")" != "$req_stamp" ]; then
  echo "setup: installing pinned requirements" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$root/requirements.txt"
  echo "$req_stamp" > "$venv/.usvuav-req"
fi
echo "setup: installing usvuav packages" >&2
# plain (non-editable) installs: they bring share/<pkg> and the ament index markers
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation \
  --force-reinstall "$root/src/usvuav_msgs_py" "$root/src/usvuav_guidance" "$root/src/usvuav_control" "$root/src/usvuav_sim"
rm -rf "$root"/src/*/build "$root"/src/*/*.egg-info
echo "$want" > "$venv/.usvuav-stamp"
