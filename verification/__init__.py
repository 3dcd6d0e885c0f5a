"""sphref verification: cases with exact answers, the harness that judges them, reports."""
