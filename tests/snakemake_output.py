"""Reading what a Snakemake dry run prints (shared by the workflow tests)."""


def job_counts(output: str) -> dict[str, int]:
    """The "Job stats" table of a dry run: rule name -> planned jobs (and "total")."""
    lines = output.splitlines()
    start = next(index for index, line in enumerate(lines) if line.startswith("Job stats"))
    counts = {}
    for line in lines[start + 3:]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            break
        counts[parts[0]] = int(parts[1])
    return counts
