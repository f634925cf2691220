# Snakemake profile: every job of tools/workflow/Snakefile becomes a Slurm job (sbatch), with the
# rule's threads as --cpus-per-task and its runtime [min] as --time. Snakemake's generic cluster
# mode learns that a job ended from files on the shared file system, so it needs no Slurm
# accounting database. Use from a submit host, in a folder every node sees:
#   snakemake -s tools/workflow/Snakefile --profile tools/workflow/profiles/slurm \
#       --config scenario=... runs=1000 shards=50 threads=4 out=results/room
# Add a partition or account to the sbatch line below as your site requires.
cluster: "sbatch --parsable --job-name=slambot-{rule} --cpus-per-task={threads} --time={resources.runtime} --output=.snakemake/slurm-%j.log"
cluster-cancel: "scancel"
jobs: 100
latency-wait: 60
restart-times: 0
