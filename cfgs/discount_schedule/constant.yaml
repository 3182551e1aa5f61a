# The paper: the n-step returns and the bootstrap use `discount` for the whole run.
name: constant
