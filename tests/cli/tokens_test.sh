#!/usr/bin/env bash
# `hexapod tokens` as a teacher runs it: the file's lines, names, roles and tokens, mode 0600, no
# overwrite without --force, fresh tokens each time, bad input (exit 2, nothing written), and the
# file working in `hexapod serve --tokens` (a teacher's and a student's token, a wrong one).
# Usage: HEXAPOD=path/to/hexapod bash tests/cli/tokens_test.sh
set -euo pipefail

source_dir=$(cd "$(dirname "$0")/../.." && pwd)
. "$(dirname "$0")/lib.sh"

# The NAME ROLE TOKEN lines of a file, comments and blank lines dropped.
entries() { sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$1"; }

# --- a class of 30 --------------------------------------------------------------------------------
run tokens --students 30 --teacher ms_lee --out class.txt
check "tokens exits 0" test "$rc" -eq 0
check "tokens says what it wrote" grep -q '30 student(s) -> class.txt (mode 0600)' err.txt
check "the file is mode 0600" test "$(stat -c %a class.txt)" = 600
check "31 entries" test "$(entries class.txt | wc -l)" -eq 31
check "every entry is NAME ROLE TOKEN" test "$(entries class.txt | awk 'NF != 3' | wc -l)" -eq 0
check "the teacher comes first" test "$(entries class.txt | head -1 | awk '{print $1, $2}')" = \
  "ms_lee teacher"
expected=$(for i in $(seq 1 30); do printf 'student%02d student\n' "$i"; done)
check "student01..student30, all students" \
  test "$(entries class.txt | tail -n +2 | awk '{print $1, $2}')" = "$expected"
check "tokens are 24 characters of A-Z a-z 0-9 _ -" \
  test "$(entries class.txt | awk '{print $3}' | grep -Ec '^[A-Za-z0-9_-]{24}$')" -eq 31
check "tokens are all different" test "$(entries class.txt | awk '{print $3}' | sort -u | wc -l)" -eq 31
# 31 x 24 symbols drawn uniformly from 64: every symbol class shows up (a constant or a
# hex-only generator would not), and no symbol is far more frequent than 744/64 = 11.6.
check "tokens use upper, lower case and digits" \
  bash -c "entries() { sed -e 's/#.*//' -e '/^[[:space:]]*\$/d' \"\$1\"; };
           t=\$(entries class.txt | awk '{print \$3}' | tr -d '\n');
           [[ \$t =~ [A-Z] && \$t =~ [a-z] && \$t =~ [0-9] ]]"
check "no symbol dominates the tokens" \
  test "$(entries class.txt | awk '{print $3}' | fold -w1 | sort | uniq -c | sort -rn | head -1 |
          awk '{print $1}')" -lt 40
before=$(sha256sum class.txt)

# --- never overwrite without --force --------------------------------------------------------------
run tokens --students 5 --teacher ms_lee --out class.txt
check "an existing file is refused with exit 2" test "$rc" -eq 2
check "the refusal names --force" grep -q 'class.txt exists; pass --force' err.txt
check "the existing file is unchanged" test "$(sha256sum class.txt)" = "$before"
chmod 644 class.txt
run tokens --students 5 --teacher ms_lee --teacher mr_kim --out class.txt --force
check "--force replaces it" test "$rc" -eq 0
check "the replacement is mode 0600 again" test "$(stat -c %a class.txt)" = 600
check "two teachers and 5 students" \
  test "$(entries class.txt | awk '{print $2}' | sort | uniq -c | awk '{print $1 $2}' | tr '\n' ' ')" = \
  "5student 2teacher "
check "no .partial file is left" test ! -e class.txt.partial

# --- fresh tokens every time, to standard output without --out -----------------------------------
run tokens --students 3 --teacher t1
check "standard output by default" test "$rc" -eq 0
cp out.txt a.txt
run tokens --students 3 --teacher t1 --out -
check "--out - is standard output" test "$rc" -eq 0
check "two runs give different tokens" \
  test -z "$(comm -12 <(entries a.txt | awk '{print $3}' | sort) <(entries out.txt | awk '{print $3}' | sort))"
run tokens --students 120 --teacher t1 --student-prefix pupil
check "three digits past 99" test "$(entries out.txt | sed -n '2p;121p' | awk '{print $1}' | tr '\n' ' ')" = \
  "pupil001 pupil120 "

# --- bad input: exit 2, a message naming the problem, nothing written -----------------------------
bad() {
  local name=$1 pattern=$2
  shift 2
  rm -f bad.txt
  run "$@"
  check "$name: exit 2" test "$rc" -eq 2
  check "$name: message" grep -Eqi "$pattern" err.txt
  check "$name: nothing written" test ! -e bad.txt
}
bad "no --teacher" 'teacher.*required' tokens --students 3 --out bad.txt
bad "no --students" 'students.*required' tokens --teacher t1 --out bad.txt
bad "negative students" 'students' tokens --students -1 --teacher t1 --out bad.txt
bad "too many students" 'students' tokens --students 1000 --teacher t1 --out bad.txt
bad "students not a number" 'students' tokens --students lots --teacher t1 --out bad.txt
bad "a name with a space" "name 'ms lee'" tokens --students 2 --teacher 'ms lee' --out bad.txt
bad "a name starting a comment" "name '#root'" tokens --students 2 --teacher '#root' --out bad.txt
bad "a teacher named like a student" "name 'student02' twice" \
  tokens --students 2 --teacher student02 --out bad.txt
bad "the same teacher twice" "name 't1' twice" tokens --students 2 --teacher t1 --teacher t1 \
  --out bad.txt
mkdir adir
bad "--out a directory" 'adir is a directory' tokens --students 2 --teacher t1 --out adir
run tokens --students 2 --teacher t1 --out no/such/dir/t.txt
check "an unwritable path: exit 1" test "$rc" -eq 1
check "an unwritable path: message" grep -q 'cannot create no/such/dir/t.txt' err.txt

# --- the file works in the server ----------------------------------------------------------------
start_server "$HEXAPOD" --data data --tokens class.txt
check "serve --tokens accepts the generated file" test -s port.txt
check "the server says it uses tokens" grep -q 'auth=tokens' serve.err
teacher=$(entries class.txt | awk '$1 == "ms_lee" {print $3}')
student=$(entries class.txt | awk '$1 == "student03" {print $3}')
cat >client.py <<'EOF'
import json, sys, urllib.request, urllib.error
port, method, path, token = sys.argv[1:5]
req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", method=method,
                             data=b"{}" if method == "POST" else None,
                             headers={"Content-Type": "application/json"})
if token:
    req.add_header("Authorization", "Bearer " + token)
try:
    with urllib.request.urlopen(req, timeout=10) as r:
        print(r.status, json.dumps(json.load(r)))
except urllib.error.HTTPError as e:
    print(e.code, e.read().decode())
EOF
http() { python3 client.py "$(cat port.txt)" "$@"; }
check "no token: 401" test "$(http GET /api/sessions '' | cut -d' ' -f1)" = 401
check "a wrong token: 401" test "$(http GET /api/sessions 'x234567890123456789012345' | cut -d' ' -f1)" = 401
reply=$(http POST /api/sessions "$student")
check "a student's token creates a session (201)" test "${reply%% *}" = 201
check "the session belongs to student03" \
  python3 -c 'import json,sys; assert json.loads(sys.argv[1].split(" ", 1)[1])["owner"] == "student03"' \
  "$reply"
reply=$(http GET /api/sessions "$teacher")
check "the teacher sees it" \
  python3 -c 'import json,sys; d = json.loads(sys.argv[1].split(" ", 1)[1]);
items = d["sessions"] if isinstance(d, dict) else d
assert [s["owner"] for s in items] == ["student03"], items' "$reply"
stop_server

# --- the example file's placeholders are refused --------------------------------------------------
run serve --port 0 --data data2 --tokens "$source_dir/docker/tokens.example"
check "docker/tokens.example cannot be used as it is (exit 2)" test "$rc" -eq 2
check "the refusal names the token rule" grep -q 'a token needs at least 16 characters' err.txt

finish
