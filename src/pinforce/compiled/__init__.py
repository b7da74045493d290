"""The compiled backend: the closed loop on CasADi symbols, generated to C, compiled once and run over many
parameter sets (docs/performance.md)."""
