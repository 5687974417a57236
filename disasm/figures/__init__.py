"""Pictures: a pile from its bitmap (pile), an evaluation's matrices (matrix), the perception
sweep's heat maps (sweep); draw holds what they share."""
