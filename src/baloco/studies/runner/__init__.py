"""What every study shares: :mod:`.cells` runs a study's independent cells (in this process, on a local Dask
cluster or on an existing one), :mod:`.table` writes each finished cell to a CSV table as it arrives (and
resumes it), :mod:`.results` holds the claims, timings, figures and numbers that ``baloco reproduce``
writes to ``results.md`` and ``results.json``, and :mod:`.sections` runs its sections, each written as it
finishes (and resumes them)."""
