#!/bin/sh
# comap-map --out FIFO: the map reaches the FIFO's reader whole, and the FIFO stays a FIFO.
#   sh comap_map_fifo_test.sh <comap-map> <folder of input files> <scratch folder>
set -eu
case "$1" in /*) program=$1 ;; *) program="$(pwd)/$1" ;; esac
data=$(cd "$2" && pwd)
work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
cp "$data/known.csv" "$data/blue.csv" .
mkfifo map.fifo
cat map.fifo > received.csv &
reader=$!
if ! "$program" --known known.csv --robot bluenao=blue.csv --out map.fifo 2> stderr.txt; then
  echo "comap-map failed:"; cat stderr.txt
  kill "$reader" 2> /dev/null || true
  exit 1
fi
wait "$reader"
[ -p map.fifo ] || { echo "map.fifo is no longer a FIFO"; exit 1; }
[ "$(head -n 1 received.csv)" = "Type,ID,X,Y,Orientation" ] || { echo "the reader did not get the map:"; cat received.csv; exit 1; }
grep -q '^Robot,bluenao,' received.csv || { echo "no row for bluenao:"; cat received.csv; exit 1; }
grep -q '^comap-map: wrote map.fifo$' stderr.txt || { echo "standard error:"; cat stderr.txt; exit 1; }
ls | grep -q '\.tmp' && { echo "a temporary file was left:"; ls; exit 1; }
exit 0
