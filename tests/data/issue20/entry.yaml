workspace: {grid: {size: [4, 3], map: "....\n.#..\n...."}}
robots: {r1: {start: [2, 0]}}
propositions: {a: {cells: [[0, 0]], robots: [r1]}, b: {cells: [[2, 2]], robots: [r1]}, c: {cells: [[3, 1]], robots: [r1]}}
sensors: {s: true}
queries: [{name: q1, when: s, then: "F b & F a & G(c -> a)"}]
