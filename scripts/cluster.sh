#!/usr/bin/env bash
# Several `jenga serve` nodes behind one nginx (issue 18's rooms, spread over
# processes): node a, b, ... each on a free port of its own, nginx on --port
# routes /rooms/<node>-<hex>/ and /nodes/<node>/ by name (deploy/nginx/jenga.conf).
# Usage: scripts/cluster.sh [--port 8080] [--host 127.0.0.1] [--nodes 2]
#                           [--bin build/jenga] [--dir DIR] [-- extra jenga serve args]
# --dir holds the rendered nginx.conf, the logs and each node's sessions-<node>
# (default: a new folder under $TMPDIR, kept afterwards for its recordings).
# Ctrl-C or SIGTERM stops every process it started. Exit status 3: no nginx
# (not installed, and not root to install it).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"

PORT=8080
HOST=127.0.0.1
NODES=2
BIN="$ROOT/build/jenga"
DIR=""
EXTRA=()
while (($#)); do
  case "$1" in
    --port) PORT="$2"; shift 2 ;;
    --host) HOST="$2"; shift 2 ;;
    --nodes) NODES="$2"; shift 2 ;;
    --bin) BIN="$2"; shift 2 ;;
    --dir) DIR="$2"; shift 2 ;;
    --) shift; EXTRA=("$@"); break ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "cluster.sh: unknown argument: $1 (see --help)" >&2; exit 2 ;;
  esac
done
if ! [[ "$PORT" =~ ^[0-9]+$ ]] || ((PORT < 1 || PORT > 65535)); then
  echo "cluster.sh: --port must be 1..65535" >&2; exit 2
fi
if ! [[ "$NODES" =~ ^[0-9]+$ ]] || ((NODES < 1 || NODES > 26)); then
  echo "cluster.sh: --nodes must be 1..26" >&2; exit 2
fi
[[ -x "$BIN" ]] || { echo "cluster.sh: no jenga executable at $BIN (build it, or give --bin)" >&2; exit 2; }
BIN="$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")"

# nginx lives in /usr/sbin, which a user's PATH often lacks
find_nginx() {
  if [[ -n "${NGINX:-}" ]]; then
    if [[ -x "$NGINX" ]]; then echo "$NGINX"; fi
  elif command -v nginx >/dev/null 2>&1; then
    command -v nginx
  elif [[ -x /usr/sbin/nginx ]]; then
    echo /usr/sbin/nginx
  fi
}
NGINX_BIN="$(find_nginx)"
if [[ -z "$NGINX_BIN" && $(id -u) -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
  # Debian 12's nginx has map, limit_conn, gzip and proxy built in (nginx-light
  # is only nginx plus the echo module there)
  echo "cluster.sh: installing nginx" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q --no-install-recommends nginx >&2 ||
    { apt-get update -q >&2 && apt-get install -y -q --no-install-recommends nginx >&2; } || true
  NGINX_BIN="$(find_nginx)"
fi
if [[ -z "$NGINX_BIN" ]]; then
  echo "cluster.sh: nginx not found; install it (sudo apt-get install nginx) or set NGINX=path" >&2
  exit 3
fi

if [[ -z "$DIR" ]]; then DIR="$(mktemp -d "${TMPDIR:-/tmp}/jenga-cluster.XXXXXX")"; fi
mkdir -p "$DIR/tmp"
DIR="$(cd "$DIR" && pwd)"
# the folder is spliced into nginx.conf unquoted
[[ "$DIR" =~ ^[A-Za-z0-9._/-]+$ ]] || { echo "cluster.sh: --dir may hold only letters, digits and ._-/ ($DIR)" >&2; exit 2; }

NODE_PIDS=()
NGINX_PID=""
# sends `sig` to the processes given and waits up to `tenths` of a second for them to end
signal_and_wait() {
  local sig="$1" tenths="$2" pid alive
  shift 2
  for pid in "$@"; do kill "-$sig" "$pid" 2>/dev/null || true; done
  for _ in $(seq "$tenths"); do
    alive=0
    for pid in "$@"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    ((alive)) || return 0
    sleep 0.1
  done
}
STOPPING=0
stop_all() {
  ((STOPPING)) && return
  STOPPING=1
  echo "cluster.sh: stopping" >&2
  # nginx first, so no new request reaches a node that is going away; a node
  # ends its streams and joins its threads, which may take a moment
  if [[ -n "$NGINX_PID" ]]; then signal_and_wait TERM 30 "$NGINX_PID"; fi
  if ((${#NODE_PIDS[@]})); then signal_and_wait TERM 100 "${NODE_PIDS[@]}"; fi
  local pid
  for pid in $NGINX_PID "${NODE_PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  # reaped here, not left to whoever inherits them
  for pid in $NGINX_PID "${NODE_PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap 'stop_all; exit 130' INT
trap 'stop_all; exit 143' TERM
trap 'stop_all' EXIT

# waits until `file` has a line matching `regex`, the process `pid` dies, or
# `seconds` pass; prints the first match
wait_for_line() {
  local file="$1" regex="$2" pid="$3" seconds="$4" line
  for _ in $(seq $((seconds * 10))); do
    line="$(grep -m1 -E "$regex" "$file" 2>/dev/null || true)"
    if [[ -n "$line" ]]; then echo "$line"; return 0; fi
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.1
  done
  return 1
}

LETTERS=(a b c d e f g h i j k l m n o p q r s t u v w x y z)
NAMES=()
UPSTREAMS=""
for ((n = 0; n < NODES; n++)); do
  node="${LETTERS[n]}"
  NAMES+=("$node")
  args=(serve --host 127.0.0.1 --port 0 --sessions "$DIR/sessions-$node")
  args+=(--node "$node" --max-connections-per-address 0)
  # every process in a session of its own: Ctrl-C in the terminal reaches only
  # this script, which stops them in order, instead of each quitting at once
  setsid "$BIN" "${args[@]}" "${EXTRA[@]}" >"$DIR/node-$node.log" 2>&1 &
  NODE_PIDS+=($!)
done
# the nodes start side by side (each builds its tower); port 0 and the printed
# line, not a port picked here, so no other process can take it in between
for ((n = 0; n < NODES; n++)); do
  node="${NAMES[n]}"
  if ! line="$(wait_for_line "$DIR/node-$node.log" 'serving on http://' "${NODE_PIDS[n]}" 60)"; then
    echo "cluster.sh: node $node did not start; its log ($DIR/node-$node.log):" >&2
    tail -n 20 "$DIR/node-$node.log" >&2
    exit 1
  fi
  addr="$(sed -E 's|.*serving on http://([^ /]+).*|\1|' <<<"$line")"
  echo "node $node: http://$addr  (pid ${NODE_PIDS[n]}, log $DIR/node-$node.log)"
  UPSTREAMS+="upstream jenga_$node { server $addr; }"$'\n    '
done

if (($(id -u) == 0)); then USER_LINE="user root;"; else USER_LINE=""; fi
# the template's opening comment explains the @...@ words, which would be filled in there too
conf="# rendered by scripts/cluster.sh from deploy/nginx/jenga.conf
$(sed '1,/^[^#]/{/^#/d}' "$ROOT/deploy/nginx/jenga.conf")"
alternation="$(IFS='|'; echo "${NAMES[*]}")"
conf="${conf//@USER@/$USER_LINE}"
conf="${conf//@DIR@/$DIR}"
conf="${conf//@LISTEN@/$HOST:$PORT}"
conf="${conf//@NODES@/$alternation}"
conf="${conf//@FIRST@/${NAMES[0]}}"
conf="${conf//@UPSTREAMS@/$UPSTREAMS}"
printf '%s\n' "$conf" >"$DIR/nginx.conf"

# -e: the log nginx writes before it has read the config is ours too
NGINX_ARGS=(-e "$DIR/error.log" -p "$DIR" -c "$DIR/nginx.conf")
if ! "$NGINX_BIN" "${NGINX_ARGS[@]}" -t -q 2>"$DIR/nginx-t.log"; then
  echo "cluster.sh: nginx rejects $DIR/nginx.conf:" >&2
  cat "$DIR/nginx-t.log" >&2
  exit 1
fi
rm -f "$DIR/nginx.pid"  # one a killed nginx left behind would say "up" at once
setsid "$NGINX_BIN" "${NGINX_ARGS[@]}" -g 'daemon off;' >"$DIR/nginx.out" 2>&1 &
NGINX_PID=$!
# nginx writes its pid file once it holds the port (not a connect: another
# process on the port would answer it); a port in use takes it ~2 s of retries
up=0
for _ in $(seq 100); do
  kill -0 "$NGINX_PID" 2>/dev/null || break
  if [[ "$(cat "$DIR/nginx.pid" 2>/dev/null)" == "$NGINX_PID" ]]; then up=1; break; fi
  sleep 0.1
done
if ((!up)); then
  echo "cluster.sh: nginx did not come up on $HOST:$PORT; $DIR/error.log:" >&2
  tail -n 20 "$DIR/error.log" >&2
  exit 1
fi
echo "nginx: pid $NGINX_PID, logs in $DIR"
echo "cluster serving on http://$HOST:$PORT  (Ctrl-C stops)"

# any process ending on its own ends the cluster: a half cluster would route
# rooms to a node that is gone
set +e
wait -n "$NGINX_PID" "${NODE_PIDS[@]}"
status=$?
echo "cluster.sh: a process ended (status $status); stopping the others" >&2
exit 1
