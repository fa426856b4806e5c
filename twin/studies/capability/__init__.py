"""Can this cell prove the pins in? The capability of its measurement for each decision it makes
(`twin capability`): a type-1 study on one as-built cell, its reproducibility over cells, the
test uncertainty ratio, and the decision risks under each guard band (issue 44)."""
