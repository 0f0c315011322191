# Counterexample found by: ltlreact fuzz tests/acceptance/data/meet.yaml --seed 0 --policy wait --schedules both
# Replay: ltlreact simulate tests/acceptance/data/meet.yaml --events counterexample.yaml --policy wait --steps 500 --out run
# Why it fails (monitor):
#   meet violated: s holds at every step of the loop (steps 5..6), but F(p & q) fails at step 5: (p & q) never holds in the loop (steps 5..6)
events: []
