"""Pictures: a pile from its bitmap (pile), an evaluation's matrices (matrix), perception's sweep."""
