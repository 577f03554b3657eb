# Shared set-up of ./scripts/reproduce and ./scripts/test (sourced, not run): the Rust toolchain parts, a virtual
# environment in .venv and the package built from this checkout. Every step is skipped when already done: a second
# run builds nothing unless a source changed, and installs nothing unless an extra is new.

set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
# One target directory for the cargo steps and the wheel build, so a rebuild is incremental.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
# The interpreter pyo3 builds against, the same for cargo and for the wheel (no spurious rebuilds).
export PYO3_PYTHON="$VENV/bin/python"
export PIP_DISABLE_PIP_VERSION_CHECK=1
# As `source .venv/bin/activate` would: the build runs the venv's `maturin` from PATH.
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
# What the installed package was built from (a hash of its sources) and which extras are installed.
STAMP="$VENV/.neurofuzzy-stamp"

section() {
    printf '\n==> %s\n' "$*"
}

need() {
    command -v "$1" >/dev/null 2>&1 || {
        echo "error: '$1' is required but not installed. $2" >&2
        exit 1
    }
}

# setup_rust: what building the package needs (cargo).
setup_rust() {
    need cargo "Install Rust with rustup (https://rustup.rs)."
}

# setup_rust_test: the toolchain parts only the tests use: rustfmt, clippy and the thumbv7em/thumbv7m targets.
setup_rust_test() {
    setup_rust
    section "Rust toolchain for the tests: rustfmt, clippy and the thumbv7em/thumbv7m targets"
    if ! command -v rustup >/dev/null 2>&1; then
        echo "rustup not found: assuming rustfmt, clippy and the thumbv7em/thumbv7m targets are installed" >&2
        return
    fi
    local installed missing=()
    installed="$(rustup component list --installed; rustup target list --installed)"
    for part in rustfmt clippy; do
        grep -q "^$part" <<<"$installed" || missing+=("$part")
    done
    [ ${#missing[@]} -eq 0 ] || rustup component add "${missing[@]}"
    missing=()
    for target in thumbv7em-none-eabihf thumbv7m-none-eabi; do
        grep -qx "$target" <<<"$installed" || missing+=("$target")
    done
    [ ${#missing[@]} -eq 0 ] || rustup target add "${missing[@]}"
    echo "up to date"
}

# The hash of everything the wheel is built from.
source_hash() {
    (
        cd "$ROOT"
        find crates python -type f ! -path '*/__pycache__/*' ! -name '*.so' ! -name '*.pyc' -print0 |
            sort -z | xargs -0 sha256sum
        sha256sum Cargo.toml Cargo.lock pyproject.toml README.md
    ) | sha256sum | cut -d' ' -f1
}

# setup_python [EXTRAS]: the virtual environment and the package, with the optional extras (e.g. "plot" or "test",
# comma-separated; "test" includes "plot").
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
        rm -f "$STAMP"
    fi
    if ! "$VENV/bin/maturin" --version >/dev/null 2>&1; then
        "$VENV/bin/python" -m pip install --quiet "maturin>=1.16,<2"
    fi

    # The stamp: the hash of the sources of the installed build, and the extras installed with it.
    local hash built="" have="" wheels="$CARGO_TARGET_DIR/neurofuzzy-wheel" wheel="" install=""
    hash="$(source_hash)"
    if [ -f "$STAMP" ]; then
        built="$(sed -n 's/^sources //p' "$STAMP")"
        have="$(sed -n 's/^extras //p' "$STAMP")"
    fi
    wheel="$(ls "$wheels"/neurofuzzy-*.whl 2>/dev/null | head -n 1 || true)"
    if [ "$hash" != "$built" ] || [ -z "$wheel" ] || ! "$VENV/bin/python" -c 'import neurofuzzy' 2>/dev/null; then
        section "Building the package (cargo's wheel profile, as pyproject.toml; two or three minutes from scratch)"
        rm -rf "$wheels"
        (cd "$ROOT" && "$VENV/bin/maturin" build --profile wheel --interpreter "$VENV/bin/python" --out "$wheels")
        wheel="$(ls "$wheels"/neurofuzzy-*.whl | head -n 1)"
        "$VENV/bin/python" -m pip install --quiet --force-reinstall --no-deps "$wheel"
        # The dependencies may have changed with pyproject.toml: check them all again.
        have=""
        install=yes
    else
        echo "the package is up to date with the sources"
    fi
    for extra in ${extras//,/ }; do
        [[ ",$have," == *",$extra,"* ]] || { have="${have:+$have,}$extra"; install=yes; }
    done
    if [ -n "$install" ]; then
        echo "installing the dependencies${have:+ with the extras [$have]}"
        "$VENV/bin/python" -m pip install --quiet "$wheel${have:+[$have]}"
    fi
    printf 'sources %s\nextras %s\n' "$hash" "$have" >"$STAMP"
    "$VENV/bin/python" -c 'import neurofuzzy; print("neurofuzzy", neurofuzzy.__version__, "installed in .venv")'
}
