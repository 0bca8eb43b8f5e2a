# "Infinitely often" does not give "eventually always".
check: refines
c1: {assumptions: "true", guarantees: "G F a"}
c2: {assumptions: "true", guarantees: "F G a"}
