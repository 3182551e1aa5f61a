"""Reading results: tidy eval tables from run folders, statistics (IQM, bootstrap intervals,
paired tests), rankings and plots. Nothing here trains."""
