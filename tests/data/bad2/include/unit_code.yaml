a: !degrees "[c for c in (1,)][0]"
