theta d alpha a
0 0 0 1
