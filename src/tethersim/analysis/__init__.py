"""Analysis of results: scalar measures of a run (analysis/measures.py)."""
