# A robot promising more (also avoiding x) under weaker assumptions refines the spec.
check: refines
c1: {assumptions: "G !o", guarantees: "F g & G !x & G !o"}
c2: {assumptions: "G !o & G p", guarantees: "F g"}
