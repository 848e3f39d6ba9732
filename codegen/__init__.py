"""Model files -> FE assembly -> modal reduction -> compiled CasADi right-hand side."""
