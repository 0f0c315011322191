workspace: {grid: {size: [2, 1]}}
robots: {r1: {start: [0, 0], stay_cost: 1}}
propositions: {a: {cells: [[0, 0]], robots: [r1]}, b: {cells: [[0, 0]], robots: [r1]}}
sensors: {s: true}
queries: [{name: q1, when: s, then: "F(a & X X X b)"}]
