"""Analysis: the paper's analytical flange-climbing model (``analytic``) and running stability
(``stability``: eigenvalues and linear critical speeds; ``bifurcation``: the ramp method)."""
