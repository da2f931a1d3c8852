#!/usr/bin/env bash
# Runs "R:FRAME" items one after another with run.sh (this session's two queues: see README.md).
HERE=$(dirname "$0")
for item in "$@"; do bash $HERE/run.sh ${item%%:*} ${item##*:}; done
