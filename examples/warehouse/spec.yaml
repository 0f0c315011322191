# Warehouse management: Case Study II (Sec. IV-B, Table II, Appendix B) of
# Singh & Saha, "An Online Planning Framework for Multi-Robot Systems with LTL
# Specification".
#
# RECONSTRUCTED: Fig. 5 is not available, so the grid, its racks and the cells
# of every proposition are a plausible layout made up from the text:
# production zones p1..p3 on the left wall, storage racks (obstacles) in two
# columns with the drop cells sd1..sd3 on their left and the pick cells
# sp1..sp3 on their right, the delivery cell d on the right wall, the UGV
# chargers g1, g2 and the UAV pad a.
#
# READINGS of the paper (stated, not silent):
# - Table II's alternation patterns are read with an inner next:
#   p1 -> X(!p1 U sd1) (the table prints a box: p1 -> G(!p1 U sd1) needs sd1
#   in the very step p1 holds, impossible as their cells differ).
# - The paper gives Pi^3 = {p1, p2, p3, a} yet reports Sigma_1 = {r1} and
#   Sigma_9 = {r3}; that holds only if the UAV's propositions are its own. So the
#   UAV's visits are the separate propositions p1_air, p2_air, p3_air (over
#   p1..p3) and d_air (over d, which phi9 names); phi9 uses them.
# - phi8's condition !b2 & b1 is kept as printed.
# The stay counts of the environment responses are assumptions.
version: 1
name: warehouse-management
workspace:
  grid:
    size: [14, 9]
    # first line is the top row y = 8; '#' is a storage rack
    map: |
      ..............
      .....#..#.....
      .....#..#.....
      .....#..#.....
      ..............
      .....#..#.....
      .....#..#.....
      .....#..#.....
      ..............
robots:
  r1: {start: g1, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}   # UGV: production -> storage
  r2: {start: g2, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}   # UGV: storage -> delivery
  r3: {start: a, motion: 8, move_cost: 1, stay_cost: 1, layer: air}      # UAV: monitors production
propositions:
  p1: {cells: [[0, 7]], robots: [r1]}        # production zone of item 1
  p2: {cells: [[0, 4]], robots: [r1]}
  p3: {cells: [[0, 1]], robots: [r1]}
  sd1: {cells: [[4, 7]], robots: [r1]}       # storage drop-off of item 1
  sd2: {cells: [[4, 4]], robots: [r1]}
  sd3: {cells: [[4, 1]], robots: [r1]}
  g1: {cells: [[2, 0]], robots: [r1]}        # charger of r1
  sp1: {cells: [[9, 7]], robots: [r2]}       # storage pick-up of item 1
  sp2: {cells: [[9, 4]], robots: [r2]}
  sp3: {cells: [[9, 1]], robots: [r2]}
  d: {cells: [[13, 4]], robots: [r2]}        # delivery location
  g2: {cells: [[11, 0]], robots: [r2]}       # charger of r2
  p1_air: {cells: [[0, 7]], robots: [r3]}    # the UAV over production zone 1
  p2_air: {cells: [[0, 4]], robots: [r3]}
  p3_air: {cells: [[0, 1]], robots: [r3]}
  d_air: {cells: [[13, 4]], robots: [r3]}    # the UAV over the delivery location
  a: {cells: [[7, 8]], robots: [r3]}         # charger of r3
sensors:
  b1: true     # battery of r_j is fine
  b2: true
  b3: true
  i1: false    # item j waits at production zone p_j
  i2: false
  i3: false
  d1: false    # item j is to be delivered from storage s_j
  d2: false
  d3: false
queries:
  - name: phi1
    when: "b1 & i1"
    then: "(F p1 & F sd1) & G((p1 -> X(!p1 U sd1)) & (sd1 -> X(!sd1 U p1)))"
  - name: phi2
    when: "b1 & i2 & !i1"
    then: "(F p2 & F sd2) & G((p2 -> X(!p2 U sd2)) & (sd2 -> X(!sd2 U p2)))"
  - name: phi3
    when: "b1 & i3 & !i1 & !i2"
    then: "(F p3 & F sd3) & G((p3 -> X(!p3 U sd3)) & (sd3 -> X(!sd3 U p3)))"
  - {name: phi4, when: "!b1", then: "F g1"}
  - name: phi5
    when: "b2 & d1"
    then: "(F sp1 & F d) & G((sp1 -> X(!sp1 U d)) & (d -> X(!d U sp1)))"
  - name: phi6
    when: "b2 & d2 & !d1"
    then: "(F sp2 & F d) & G((sp2 -> X(!sp2 U d)) & (d -> X(!d U sp2)))"
  - name: phi7
    when: "b2 & d3 & !d1 & !d2"
    then: "(F sp3 & F d) & G((sp3 -> X(!sp3 U d)) & (d -> X(!d U sp3)))"
  - {name: phi8, when: "!b2 & b1", then: "F g2"}
  - {name: phi9, when: "b3", then: "F p1_air & F p2_air & F p3_air & F d_air"}
  - {name: phi10, when: "!b3", then: "F a"}
environment:
  b1: {normal: true, response: [{prop: g1, robots: [r1], stay: 3}]}
  b2: {normal: true, response: [{prop: g2, robots: [r2], stay: 3}]}
  b3: {normal: true, response: [{prop: a, robots: [r3], stay: 3}]}
  i1: {normal: false, response: [{prop: p1}, {prop: sd1}]}    # picked at p1, dropped at sd1
  i2: {normal: false, response: [{prop: p2}, {prop: sd2}]}
  i3: {normal: false, response: [{prop: p3}, {prop: sd3}]}
  d1: {normal: false, response: [{prop: sp1}, {prop: d}]}     # picked at sp1, delivered at d
  d2: {normal: false, response: [{prop: sp2}, {prop: d}]}
  d3: {normal: false, response: [{prop: sp3}, {prop: d}]}
events: events.yaml
