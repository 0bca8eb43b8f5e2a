# Assuming more than the specification allows breaks refinement.
check: refines
c1: {assumptions: "G e & G f", guarantees: "F x"}
c2: {assumptions: "G e", guarantees: "F x"}
