# tests/cli/script_start.sh — sourced by the cli scripts that take TABLETSIM SOURCE_DIR WORKDIR:
# sets bin, src and work, empties the work directory, and gives fail() (which marks the script
# failed and goes on, so that one run lists every failure).
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
status=0
fail() { echo "FAIL: $*"; status=1; }
