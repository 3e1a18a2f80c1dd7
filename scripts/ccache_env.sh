# Sourced by the build scripts: ccache hits across clones in other folders (CI builds a fresh
# clone): paths under the repository are hashed relative to it, the working directory not at all.
CCACHE_BASEDIR="$(pwd)"
export CCACHE_BASEDIR
export CCACHE_NOHASHDIR=true
