# Shared set-up of ./scripts/reproduce and ./scripts/test (sourced, not run): the Rust targets and components, a
# virtual environment in .venv and the package built from this checkout. Every step is a no-op when already done.

set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
# One target directory for the cargo steps and the wheel build, so a rebuild is incremental.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
# The interpreter pyo3 builds against, the same for cargo and for the wheel (no spurious rebuilds).
export PYO3_PYTHON="$VENV/bin/python"
export PIP_DISABLE_PIP_VERSION_CHECK=1
# As `source .venv/bin/activate` would: the build backend runs the venv's `maturin` from PATH.
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"

section() {
    printf '\n==> %s\n' "$*"
}

need() {
    command -v "$1" >/dev/null 2>&1 || {
        echo "error: '$1' is required but not installed. $2" >&2
        exit 1
    }
}

setup_rust() {
    section "Rust toolchain: rustfmt, clippy and the thumbv7em/thumbv7m targets"
    need cargo "Install Rust with rustup (https://rustup.rs)."
    if command -v rustup >/dev/null 2>&1; then
        rustup component add rustfmt clippy
        rustup target add thumbv7em-none-eabihf thumbv7m-none-eabi
    else
        echo "rustup not found: assuming rustfmt, clippy and the thumbv7em/thumbv7m targets are installed" >&2
    fi
}

# setup_python [EXTRAS]: the virtual environment and the package, with the optional extras (e.g. "test").
setup_python() {
    local extras="${1:-}"
    section "Python: virtual environment in .venv and the package${extras:+ with [$extras]}"
    if [ ! -x "$VENV/bin/python" ]; then
        local python="${PYTHON:-}"
        if [ -z "$python" ]; then
            for candidate in python3 python; do
                if command -v "$candidate" >/dev/null 2>&1; then
                    python="$candidate"
                    break
                fi
            done
        fi
        [ -n "$python" ] || { echo "error: Python >= 3.9 is required (set PYTHON=/path/to/python3)" >&2; exit 1; }
        "$python" -c 'import sys; sys.exit(sys.version_info < (3, 9))' ||
            { echo "error: $python is older than Python 3.9" >&2; exit 1; }
        "$python" -m venv "$VENV"
    fi
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet "maturin>=1.16,<2"
    # In-tree build with the venv's maturin: the wheel's cargo build reuses $CARGO_TARGET_DIR.
    "$VENV/bin/python" -m pip install --quiet --no-build-isolation "$ROOT${extras:+[$extras]}"
    "$VENV/bin/python" -c 'import neurofuzzy; print("neurofuzzy", neurofuzzy.__version__, "installed in .venv")'
}
