"""The coefficients of RKN4(3)4FM (Dormand, El-Mikkawy & Prince, "Families of
Runge-Kutta-Nystrom formulae", IMA J. Numer. Anal. 7 (1987) 235-250), exact.

Nonzero entries as (stage, "numerator/denominator"), stages numbered from 0, in the
layout of rkn12_tableau.py: A_BAR[i] the row i of the position matrix, B_BAR and B
the position and velocity weights of the 4th-order solution, B_BAR_ERR and B_ERR
those of the 4th-order solution less the embedded 3rd-order one. The last stage is
the new state's (its row is B_BAR, c = 1): 3 evaluations a step.
tests/unit/test_rkn4.py checks the order conditions in exact arithmetic.
"""

C = ("0", "1/4", "7/10", "1")

A_BAR = (
    (),
    ((0, "1/32"),),
    ((0, "7/1000"), (1, "119/500")),
    ((0, "1/14"), (1, "8/27"), (2, "25/189")),
)

B_BAR = ((0, "1/14"), (1, "8/27"), (2, "25/189"))

B = ((0, "1/14"), (1, "32/81"), (2, "250/567"), (3, "5/54"))

B_BAR_ERR = ((0, "62/525"), (1, "-203/1350"), (2, "-67/3780"), (3, "1/20"))

B_ERR = ((0, "-23/42"), (1, "92/81"), (2, "-575/567"), (3, "23/54"))
