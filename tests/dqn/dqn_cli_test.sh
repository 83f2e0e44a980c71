#!/bin/sh
# parallax-dqn's command line:
# - eval-policy's defaults are the deployed shield and the soak's 60 s mission; train-dqn's
#   are the teach recipe with the bare shield (--recipe paper: the paper's learner);
# - --shield-config bare and --max-steps give the old evaluation;
# - a bad preset is refused, and so is an option whose number is not one, and an option the
#   command does not have (train-dqn's --episodes given to eval-policy), each named;
# - train-dqn --snapshot-every writes loadable checkpoints.
# usage: dqn_cli_test.sh PARALLAX_DQN MODELS_DIR
set -u
DQN=$1
MODELS=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
has() { grep -q "$2" "$1" || fail "$1 lacks $2"; }

"$DQN" eval-policy --model "$MODELS/policy_dqn.pxpl" --worlds random:1-5 --report "$T/d.json" \
  > "$T/d.log" 2>&1 || fail "default eval-policy: $(cat "$T/d.log")"
has "$T/d.json" '"max_steps": 600'
has "$T/d.json" '"margin_m": 0.1'
has "$T/d.json" '"avoid_unseen": true'
has "$T/d.json" '"memory_body_depth_m": 0.2'
has "$T/d.json" '"success_rate"'

"$DQN" eval-policy --model "$MODELS/policy_dqn.pxpl" --worlds random:1-5 --shield-config bare \
  --max-steps 300 --report "$T/b.json" > "$T/b.log" 2>&1 || fail "bare eval-policy"
has "$T/b.json" '"max_steps": 300'
has "$T/b.json" '"margin_m": 0.03'
has "$T/b.json" '"avoid_unseen": false'
has "$T/b.json" '"memory_body_depth_m": 0.0'

if "$DQN" eval-policy --worlds random:1-2 --shield-config nope --report "$T/x.json" \
  > "$T/x.log" 2>&1; then
  fail "--shield-config nope was accepted"
fi
has "$T/x.log" "shield-config: 'nope' is not one of deployed|bare"
[ ! -e "$T/x.json" ] || fail "a refused run wrote a report"
if "$DQN" eval-policy --worlds random:1-2 --max-steps abc --report "$T/y.json" \
  > "$T/y.log" 2>&1; then
  fail "--max-steps abc was accepted"
fi
has "$T/y.log" "max-steps: 'abc' is not an integer"
if "$DQN" eval-policy --worlds random:1-2 --episodes 5 --report "$T/z.json" \
  > "$T/z.log" 2>&1; then
  fail "eval-policy --episodes was accepted"
fi
has "$T/z.log" "unknown option --episodes"
[ ! -e "$T/z.json" ] || fail "a refused run wrote a report"

"$DQN" train-dqn --world paper6x6 --seed 1 --episodes 3 --snapshot-every 1 --quiet \
  --report "$T/t.json" > "$T/t.log" 2>&1 || fail "train-dqn: $(cat "$T/t.log")"
has "$T/t.json" '"shield_margin_m": 0.03'  # train-dqn's default is the bare shield
has "$T/t.json" '"recipe": "teach"'
has "$T/t.json" '"shield_penalty": 30.0'
has "$T/t.json" '"n_step": 3'
"$DQN" train-dqn --world paper6x6 --seed 1 --episodes 2 --recipe paper --quiet \
  --report "$T/p.json" > "$T/p.log" 2>&1 || fail "train-dqn --recipe paper: $(cat "$T/p.log")"
has "$T/p.json" '"use_shield": false'
has "$T/p.json" '"shield_penalty": 0.0'
has "$T/p.json" '"n_step": 1'
has "$T/p.json" '"heading_gain": 5.0'
if "$DQN" train-dqn --world paper6x6 --episodes 2 --recipe nope --report "$T/n.json" \
  > "$T/n.log" 2>&1; then
  fail "--recipe nope was accepted"
fi
has "$T/n.log" "recipe: 'nope' is not one of teach|paper"
for e in 1 2 3; do
  f=$(printf '%s/t_ep%05d.pxpl' "$T" "$e")
  [ -s "$f" ] || fail "no snapshot $f"
done
"$DQN" eval-policy --model "$T/t_ep00003.pxpl" --worlds paper6x6 --report "$T/s.json" \
  > "$T/s.log" 2>&1 || fail "snapshot does not load: $(cat "$T/s.log")"
echo "dqn cli: ok"
