#!/usr/bin/env bash
# Stand-in for the hylivo binary in the bench tests: `sim` writes a small
# sequence, `run` writes a run folder whose quality depends on --frontend, or
# fails in the ways a real run can (model missing, error, crash, hang).
set -euo pipefail
cmd=$1; shift
out=""; frontend=""; gt=""; sets=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --out) out=$2; shift 2;;
    --frontend) frontend=$2; shift 2;;
    --gt) gt=$2; shift 2;;
    --set) sets="$sets $2"; shift 2;;
    *) shift;;
  esac
done
mkdir -p "$out"
if [[ $cmd == sim ]]; then
  echo "bag" > "$out/sequence.bag"; echo "name: fake" > "$out/config.yaml"
  awk 'BEGIN { for (i = 0; i < 200; i++) { t = i * 0.05; printf "%.9f %.6f %.6f %.6f 0 0 0 1\n", 100 + t, 5 * cos(t), 5 * sin(t), 0.2 * t } }' > "$out/groundtruth.tum"
  exit 0
fi
echo "$frontend$sets" >> "$(dirname "$0")/invocations.txt"
case $frontend in
  sp_sg) echo "hylivo run: error: model file 'superglue.safetensors' not found in models dir" >&2; exit 9;;
  orb_hd) echo "hylivo run: error: estimator diverged at 101.2 s" >&2; exit 10;;
  xfeat_lg) kill -SEGV $$;;
  xfeat_mnn) sleep 20;;
esac
amp=0.2; [[ $frontend == sd ]] && amp=0.05
awk -v a=$amp '{ printf "%s %.6f %s %s %s %s %s %s\n", $1, $2 + a * sin(7 * $1), $3, $4, $5, $6, $7, $8 }' "$gt" > "$out/trajectory.tum"
cp "$gt" "$out/groundtruth.tum"
{
  echo "stamp,kind,retrieveFromVisualSparseMap,SparseMapSize,FeatureNum,initial_matches,inlier_matches"
  for i in 0 1 2 3; do echo "10$i.0,lidar,,,,,"; echo "10$i.05,camera,1.5,$((100 + i)),500,300,$((200 + i))"; done
} > "$out/frames.csv"
printf 't_s,cpu_percent,rss_mb,gpu_util_percent,gpu_mem_mb\n0.1,90,100,,\n0.2,110,120,,\n' > "$out/resources.csv"
echo "{\"status\": \"ok\", \"frontend\": \"$frontend\", \"realtime_factor\": 2.5, \"wall_time_s\": 4.0}" > "$out/summary.json"
