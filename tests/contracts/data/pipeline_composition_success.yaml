# A producer that eventually sends, and a consumer that answers every request, together
# refine "eventually an answer" with no assumption.
check: composition_refines
c1: {assumptions: "true", guarantees: "F req"}
c2: {assumptions: "true", guarantees: "G (req -> F ans)"}
target: {assumptions: "true", guarantees: "F ans"}
