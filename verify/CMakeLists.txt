# verify: checks of Theorem 2 / Assumption 3 (later issue), the simulator tool
