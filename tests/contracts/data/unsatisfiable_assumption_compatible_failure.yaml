# No environment can keep a true for ever and make it false once.
check: compatible
c1: {assumptions: "G a & F !a", guarantees: "b"}
