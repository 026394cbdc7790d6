#!/usr/bin/env bash
# Fails when src/ or bench/ draws through a standard-library distribution or shuffle, whose
# algorithms each library chooses (common/rng.h has portable draws). Usage: no_std_distributions.sh ROOT
set -euo pipefail
root=${1:?usage: no_std_distributions.sh ROOT}
pattern='std::([a-z_]+_distribution|shuffle|random_shuffle|sample|generate_canonical)\b'
# the pattern itself must catch what it is for
for probe in 'std::normal_distribution<double> n;' 'std::shuffle(a, b, g);' \
             'std::uniform_int_distribution<int>' 'std::generate_canonical<double, 53>(g)'; do
  if ! grep -qE "$pattern" <<<"$probe"; then
    echo "no_std_distributions: the pattern misses '$probe'" >&2
    exit 1
  fi
done
if hits=$(grep -rnE "$pattern" "$root/src" "$root/bench" --include='*.h' --include='*.cc'); then
  echo "standard-library distributions or shuffles (use common/rng.h):" >&2
  echo "$hits" >&2
  exit 1
fi
echo "no std distributions in src/ or bench/"
