#!/usr/bin/env bash
# Markdown tables of a campaign's quasi-static curves and orientation.
# Usage: scripts/campaign_table.sh campaign.db
set -euo pipefail
DB="$1"
echo "| Q | mu_c | N1_c/p_y | N2_c/p_y | phi_c | Z_c |"
echo "|---|---|---|---|---|---|"
sqlite3 -batch -noheader -separator ' | ' "$DB" "
select '| ' || printf('%g', q),
  max(case when quantity = 'mu' then printf('%.3f ± %.3f', value, error) end),
  max(case when quantity = 'n1' then printf('%.3f ± %.3f', value, error) end),
  max(case when quantity = 'n2' then printf('%.3f ± %.3f', value, error) end),
  max(case when quantity = 'phi' then printf('%.4f ± %.4f', value, error) end),
  max(case when quantity = 'z' then printf('%.2f ± %.2f', value, error) end) || ' |'
from curves where fit = 'fixed' group by q order by q"
echo
echo "| Q | I | theta_av (deg) | S | phi | Z |"
echo "|---|---|---|---|---|---|"
sqlite3 -batch -noheader -separator ' | ' "$DB" "
select '| ' || printf('%g', p.q), printf('%.3g', p.inertial),
  printf('%.1f ± %.1f', p.theta_av, p.theta_av_err), printf('%.3f ± %.3f', p.s, p.s_err),
  printf('%.4f', p.phi), printf('%.2f', p.z) || ' |'
from results_by_point p
where p.q > 1 and p.inertial = (select min(inertial) from results_by_point r where r.q = p.q)
order by p.q"
