# Snakemake profile: the hylivo benchmark on a Slurm cluster (Snakemake 7.x's own Slurm support,
# Debian 12's snakemake package). Every job is one sbatch job; run it from a login node in a
# folder on the shared file system:
#
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm \
#       --config plan=config/bench/seeds.yaml out=runs/seeds
#   (or: hylivo bench --plan config/bench/seeds.yaml --out runs/seeds --engine snakemake \
#        --profile workflow/profiles/slurm)
#
# Edit the site keys below: the partition, the time limit and the memory of each job.
slurm: true
jobs: 100                # sbatch jobs queued at once
latency-wait: 60         # seconds to wait for a job's files to appear on the shared file system
keep-going: true         # a failed job does not stop the others
rerun-incomplete: true   # a job the cluster killed midway is run again
printshellcmds: true
default-resources:
  - slurm_partition=main # sbatch --partition: your partition (sinfo -s lists them)
  - runtime=60           # sbatch --time, minutes per job (a 60 s simulated sequence takes 1-2 minutes;
                         # recorded sequences of hours need hours)
  # - slurm_account=lab  # sbatch --account, where the site needs one
set-resources:           # sbatch --mem, MiB per job: raise it for long recorded sequences (the voxel and
                         # visual maps grow with the area covered)
  - sequence:mem_mb=2000
  - run:mem_mb=4000
  - report:mem_mb=2000
