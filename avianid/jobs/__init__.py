"""One run of one job (perch, ground) for every caller alike, and its result directory."""
