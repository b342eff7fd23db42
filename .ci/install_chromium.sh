#!/usr/bin/env bash
# Headless Chromium (Debian's package chromium), for the test that opens the HTML report in a
# real browser (tests/workflow/test_report_browser.py). Run by .ci/run; a quick no-op where
# /usr/bin/chromium exists. Without root apt-get it says so and the test skips.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
  exit 0
fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null
else
  echo "install_chromium: no /usr/bin/chromium, and no root apt-get to install it: the report's browser test will skip"
fi
