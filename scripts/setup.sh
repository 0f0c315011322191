#!/usr/bin/env bash
# Install ltlreact and everything it needs into ./.venv (idempotent).
# Spot: if `import spot` already works for python3 (e.g. Spot built from source
# with --enable-python), the venv sees the system site-packages and spottl is
# not installed; otherwise the prebuilt `spottl` wheel is installed.
# Spin (the model checker behind `ltlreact prove`) comes from Debian's packages.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  if "$PY" -c "import spot" >/dev/null 2>&1; then
    echo "setup: using the Spot already installed for $PY"
    "$PY" -m venv --system-site-packages .venv
  else
    "$PY" -m venv .venv
  fi
fi
.venv/bin/python -m pip install -q --upgrade pip >/dev/null
if .venv/bin/python -c "import spot" >/dev/null 2>&1; then
  .venv/bin/python -m pip install -q -e ".[dev]"
else
  .venv/bin/python -m pip install -q -e ".[dev,spot]"
fi
if ! command -v spin >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing spin (Debian package) for ltlreact prove"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq spin) >/dev/null 2>&1 \
      || echo "setup: could not install spin; 'ltlreact prove' will report its Promela check as skipped" >&2
  else
    echo "setup: spin not found; install it (apt-get install spin) for 'ltlreact prove'" >&2
  fi
fi
# ROS 1 from Debian's packages runs `ltlreact ros` (the manager as a ROS node) and its live test
# (tests/test_ros_live.py skips, saying why, without it). Debian installs rospy for
# /usr/bin/python3; ltlreact.ros.ros1 finds it there when the venv's Python does not.
ROS_DEBS="python3-rospy python3-rosmaster python3-roslaunch python3-geometry-msgs python3-nav-msgs python3-std-msgs"
if ! { command -v rosmaster >/dev/null 2>&1 && command -v roslaunch >/dev/null 2>&1 && [ -f /usr/lib/python3/dist-packages/rospy/__init__.py ] \
       && [ -d /usr/lib/python3/dist-packages/nav_msgs ] && [ -d /usr/lib/python3/dist-packages/geometry_msgs ]; }; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing ROS 1 (Debian packages) for ltlreact ros"
    # shellcheck disable=SC2086
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends $ROS_DEBS) >/dev/null 2>&1 \
      || echo "setup: could not install ROS 1; 'ltlreact ros' and its live test need: apt-get install $ROS_DEBS" >&2
  else
    echo "setup: ROS 1 not found; for 'ltlreact ros' install (as root): apt-get install $ROS_DEBS" >&2
  fi
fi
# A minimal TeX (Debian's packages; booktabs is in texlive-latex-extra) lets the test suite
# compile report.tex (tests/test_report_latex.py skips, saying why, without it).
if ! command -v pdflatex >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing a minimal TeX (Debian packages) for ltlreact report's report.tex"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends texlive-latex-base texlive-latex-recommended \
        texlive-latex-extra latexmk poppler-utils) >/dev/null 2>&1 \
      || echo "setup: could not install TeX; the report's LaTeX compile test will be skipped" >&2
  else
    echo "setup: pdflatex not found; install texlive-latex-base, texlive-latex-recommended," \
         "texlive-latex-extra (apt-get) to compile report.tex; its test is skipped" >&2
  fi
fi
.venv/bin/python -c "import spot, ltlreact; print('setup: ltlreact', ltlreact.__version__, 'with Spot', spot.version())"
# numba compiles the planner's kernels on first use (once per machine, kept in __pycache__)
.venv/bin/python -m ltlreact.planner.warmup
