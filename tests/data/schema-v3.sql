-- A schema-3 database written by rodflow 0.1.0 (git 6bbaa82, the release before schema 4):
-- 3 done tasks (Q = 1, 1.5 at I = 0.1; Q = 1.5 at I = 0.05, seed 2) and 1 queued (Q = 1, I = 0.05).
-- Made with: rodflow submit/worker --particles 100 --strain-equilibrate 0.2 --strain-average 0.3; sqlite3 .dump
PRAGMA foreign_keys=OFF;
BEGIN TRANSACTION;
CREATE TABLE tasks (
  id INTEGER PRIMARY KEY,
  q REAL NOT NULL,
  inertial_number REAL NOT NULL,
  seed INTEGER NOT NULL,
  params_json TEXT NOT NULL,
  params_hash TEXT NOT NULL UNIQUE,
  state TEXT NOT NULL DEFAULT 'queued'
    CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_owner TEXT,
  lease_token TEXT,
  lease_expiry REAL,
  heartbeat REAL,
  progress REAL NOT NULL DEFAULT 0,
  progress_text TEXT NOT NULL DEFAULT '',
  checkpoint_path TEXT,
  checkpoint_step INTEGER NOT NULL DEFAULT 0,
  last_error TEXT,
  parent_id INTEGER REFERENCES tasks(id),
  submitted_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);
INSERT INTO tasks VALUES(1,1.0,0.10000000000000000555,1,replace('{\n  "q": 1,\n  "inertial": 0.10000000000000001,\n  "seed": 1,\n  "particles": 100,\n  "restitution": 0.5,\n  "pressure": 0.001,\n  "volume_fraction": 0,\n  "strain_equilibrate": 0.20000000000000001,\n  "strain_average": 0.29999999999999999,\n  "dt_fraction": 0.01,\n  "polydispersity": 0.10000000000000001,\n  "skin": 0.29999999999999999,\n  "sample_strain": 0.01,\n  "controller_time": 2,\n  "controller_gain": 1,\n  "overlap_limit": 0.5,\n  "theta_bins": 36,\n  "profile_bins": 10,\n  "path": "auto",\n  "dissipation_map": 0,\n  "map_band_rings": 8,\n  "map_cap_rings": 8\n}','\n',char(10)),'778138c421513d41','done',1,NULL,NULL,NULL,1797495117.4800632,1.0,'[done] strain 0.500 / 0.500, step 94083, 1.71e+07 particle-steps/s, ETA 0h00m00s',NULL,0,NULL,NULL,'2026-12-17T08:11:56.895Z','2026-12-17T08:11:57.486Z');
INSERT INTO tasks VALUES(2,1.5,0.10000000000000000555,1,replace('{\n  "q": 1.5,\n  "inertial": 0.10000000000000001,\n  "seed": 1,\n  "particles": 100,\n  "restitution": 0.5,\n  "pressure": 0.001,\n  "volume_fraction": 0,\n  "strain_equilibrate": 0.20000000000000001,\n  "strain_average": 0.29999999999999999,\n  "dt_fraction": 0.01,\n  "polydispersity": 0.10000000000000001,\n  "skin": 0.29999999999999999,\n  "sample_strain": 0.01,\n  "controller_time": 2,\n  "controller_gain": 1,\n  "overlap_limit": 0.5,\n  "theta_bins": 36,\n  "profile_bins": 10,\n  "path": "auto",\n  "dissipation_map": 0,\n  "map_band_rings": 8,\n  "map_cap_rings": 8\n}','\n',char(10)),'3845b334f73658c8','done',1,NULL,NULL,NULL,1797495119.2115683555,1.0,'[done] strain 0.500 / 0.500, step 116754, 6.77e+06 particle-steps/s, ETA 0h00m00s',NULL,0,NULL,NULL,'2026-12-17T08:11:56.895Z','2026-12-17T08:11:59.216Z');
INSERT INTO tasks VALUES(3,1.5,0.050000000000000002775,2,replace('{\n  "q": 1.5,\n  "inertial": 0.050000000000000003,\n  "seed": 2,\n  "particles": 100,\n  "restitution": 0.5,\n  "pressure": 0.001,\n  "volume_fraction": 0,\n  "strain_equilibrate": 0.20000000000000001,\n  "strain_average": 0.29999999999999999,\n  "dt_fraction": 0.01,\n  "polydispersity": 0.10000000000000001,\n  "skin": 0.29999999999999999,\n  "sample_strain": 0.01,\n  "controller_time": 2,\n  "controller_gain": 1,\n  "overlap_limit": 0.5,\n  "theta_bins": 36,\n  "profile_bins": 10,\n  "path": "auto",\n  "dissipation_map": 0,\n  "map_band_rings": 8,\n  "map_cap_rings": 8\n}','\n',char(10)),'b9d779b4a0cf8985','done',1,NULL,NULL,NULL,1797495121.0812745094,1.0,'[done] strain 0.500 / 0.500, step 124460, 6.67e+06 particle-steps/s, ETA 0h00m00s',NULL,0,NULL,NULL,'2026-12-17T08:11:56.915Z','2026-12-17T08:12:01.086Z');
INSERT INTO tasks VALUES(4,1.0,0.050000000000000002775,1,replace('{\n  "q": 1,\n  "inertial": 0.050000000000000003,\n  "seed": 1,\n  "particles": 100,\n  "restitution": 0.5,\n  "pressure": 0.001,\n  "volume_fraction": 0,\n  "strain_equilibrate": 0.20000000000000001,\n  "strain_average": 0.29999999999999999,\n  "dt_fraction": 0.01,\n  "polydispersity": 0.10000000000000001,\n  "skin": 0.29999999999999999,\n  "sample_strain": 0.01,\n  "controller_time": 2,\n  "controller_gain": 1,\n  "overlap_limit": 0.5,\n  "theta_bins": 36,\n  "profile_bins": 10,\n  "path": "auto",\n  "dissipation_map": 0,\n  "map_band_rings": 8,\n  "map_cap_rings": 8\n}','\n',char(10)),'755bb435aee4b903','queued',0,NULL,NULL,NULL,NULL,0.0,'',NULL,0,NULL,NULL,'2026-12-17T08:12:05.300Z','2026-12-17T08:12:05.300Z');
CREATE TABLE attempts (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  owner TEXT NOT NULL,
  started_at TEXT NOT NULL,
  ended_at TEXT,
  resumed_from_step INTEGER NOT NULL DEFAULT 0,
  outcome TEXT NOT NULL
    CHECK (outcome IN ('running', 'done', 'failed', 'released', 'lost', 'cancelled'))
);
INSERT INTO attempts VALUES(1,1,'vm',9924,'vm:9924','2026-12-17T08:11:56.928Z','2026-12-17T08:11:57.486Z',0,'done');
INSERT INTO attempts VALUES(2,2,'vm',9924,'vm:9924','2026-12-17T08:11:57.486Z','2026-12-17T08:11:59.216Z',0,'done');
INSERT INTO attempts VALUES(3,3,'vm',9924,'vm:9924','2026-12-17T08:11:59.216Z','2026-12-17T08:12:01.086Z',0,'done');
CREATE TABLE results (
  task_id INTEGER PRIMARY KEY REFERENCES tasks(id),
  mu REAL, mu_err REAL,
  n1 REAL, n1_err REAL,
  n2 REAL, n2_err REAL,
  phi REAL, phi_err REAL,
  z REAL, z_err REAL,
  z_nr REAL, z_nr_err REAL,
  theta_av REAL, theta_av_err REAL,
  s REAL, s_err REAL,
  p REAL, p_err REAL,
  inertial_measured REAL, inertial_measured_err REAL,
  strain_averaged REAL,
  steps REAL,
  samples REAL,
  wall_seconds REAL,
  particle_steps_per_second REAL,
  version TEXT,
  git_hash TEXT,
  build_type TEXT,
  compiler TEXT,
  host TEXT,
  extra_json TEXT,
  finished_at TEXT NOT NULL
, strain_steady REAL, strain_total REAL, stop_reason TEXT, cpu_seconds REAL);
INSERT INTO results VALUES(1,0.22424432534978333553,0.026906607315717614298,-0.19200491083409132464,0.041939596753666895379,0.11362393589395511361,0.038109968524023506153,0.61355271575294856312,0.00074940243244414953254,3.7632258064516128648,0.075376082499639160405,4.0826047259344218076,0.044382155355842577149,NULL,NULL,NULL,NULL,0.0010682211211774041061,2.6687261340880340195e-05,0.10186949055080328496,0.00074656501166700430915,0.29992844061053647308,94083.0,31.0,0.55124731000000792846,17067294.169652935117,'0.1.0','6bbaa82','Release','GNU 12.2.0','vm',replace('{\n  "mu": 0.22424432534978334,\n  "mu_err": 0.026906607315717614,\n  "n1": -0.19200491083409132,\n  "n1_err": 0.041939596753666895,\n  "n2": 0.11362393589395511,\n  "n2_err": 0.038109968524023506,\n  "phi": 0.61355271575294856,\n  "phi_err": 0.00074940243244414953,\n  "z": 3.7632258064516129,\n  "z_err": 0.07537608249963916,\n  "z_nr": 4.0826047259344218,\n  "z_nr_err": 0.044382155355842577,\n  "p": 0.0010682211211774041,\n  "p_err": 2.668726134088034e-05,\n  "sxx": -0.0011583497497688138,\n  "sxx_err": 4.1636447062281962e-05,\n  "syy": -0.0009663448389347221,\n  "syy_err": 1.4067152659732094e-05,\n  "szz": -0.0010799687748286771,\n  "szz_err": 4.0993671445665966e-05,\n  "sxy": 0.00022424432534978335,\n  "sxy_err": 2.6906607315717606e-05,\n  "syx": 0.00022424432534978335,\n  "syx_err": 2.6906607315717609e-05,\n  "ly": 4.6025214395067247,\n  "ly_err": 0.0056312810478599271,\n  "theta_av": 0,\n  "theta_av_err": 0,\n  "s": 0,\n  "s_err": 0,\n  "ke": 1.2811699499981668e-05,\n  "ke_err": 6.9697512775698979e-07,\n  "inertial": 0.10186949055080328,\n  "inertial_err": 0.00074656501166700431,\n  "dissipation": 7.372204346145775e-05,\n  "dissipation_err": 4.5092596404791719e-06,\n  "velocity_profile_max_deviation": 0.065209716214808117,\n  "velocity_profile_vx": [-0.41613043272608807, -0.32128875662130091, -0.2028873100402537, -0.084790283785191906, -0.075420240706527933, -0.011268105504984534, 0.11684940497258028, 0.19986274256160594, 0.34103278846953156, 0.41435710071292553],\n  "preparation_steps": 84477\n}','\n',char(10)),'2026-12-17T08:11:57.486Z',0.2000000000000000111,0.50003254899050531001,'fixed_strain',0.47572388400000004127);
INSERT INTO results VALUES(2,0.26820808880853824751,0.015222860201264936524,0.0093488381731347911657,0.020851533918346074752,-0.1162380006918464631,0.023653805983699302539,0.67169057230723094864,0.0012020054553849319339,4.65266666666666584,0.077161412622395689209,4.8665451400013681748,0.046713708175150261969,34.755288834681294929,0.90593024116463682915,0.29555815132429752445,0.017030414096826922143,0.0010023419518848932993,2.2962166521791959007e-05,0.097970757341157010955,0.00064493157768999030861,0.29807320931489422743,116754.0,30.0,1.7253475459999663144,6766984.4415220376104,'0.1.0','6bbaa82','Release','GNU 12.2.0','vm',replace('{\n  "mu": 0.26820808880853825,\n  "mu_err": 0.015222860201264937,\n  "n1": 0.0093488381731347912,\n  "n1_err": 0.020851533918346075,\n  "n2": -0.11623800069184646,\n  "n2_err": 0.023653805983699303,\n  "phi": 0.67169057230723095,\n  "phi_err": 0.0012020054553849319,\n  "z": 4.6526666666666658,\n  "z_err": 0.077161412622395689,\n  "z_nr": 4.8665451400013682,\n  "z_nr_err": 0.046713708175150262,\n  "p": 0.0010023419518848933,\n  "p_err": 2.2962166521791959e-05,\n  "sxx": -0.0010348553933334189,\n  "sxx_err": 2.7645832270956661e-05,\n  "syy": -0.0010442042315065539,\n  "syy_err": 1.3600666424080976e-05,\n  "szz": -0.00092796623081470753,\n  "szz_err": 3.1656468055442172e-05,\n  "sxy": 0.00026820808880853835,\n  "sxy_err": 1.5222860201264942e-05,\n  "syx": 0.0002713488590184417,\n  "syx_err": 1.5163451524485998e-05,\n  "ly": 5.0663629061927429,\n  "ly_err": 0.0090685763693809027,\n  "theta_av": 34.755288834681295,\n  "theta_av_err": 0.90593024116463683,\n  "s": 0.29555815132429752,\n  "s_err": 0.017030414096826922,\n  "ke": 3.8962139222180778e-05,\n  "ke_err": 1.4925066217186643e-06,\n  "inertial": 0.097970757341157011,\n  "inertial_err": 0.00064493157768999031,\n  "dissipation": 0.00010545190307181082,\n  "dissipation_err": 5.926452219953175e-06,\n  "velocity_profile_max_deviation": 0.091474932079581239,\n  "velocity_profile_vx": [-0.43785599629368793, -0.40339992313303136, -0.34147493207958124, -0.17379148554877388, -0.031070598511653637, 0.079498959594502136, 0.15584638557700875, 0.25767410724363848, 0.37138737460686522, 0.52675607314368778],\n  "preparation_steps": 109493\n}','\n',char(10)),'2026-12-17T08:11:59.216Z',0.2000000000000000111,0.50000132349446280155,'fixed_strain',1.5137796439999999797);
INSERT INTO results VALUES(3,0.23337557289075133715,0.014238010469155059148,0.11132633862886250064,0.016445863054187697532,-0.11727958434726294678,0.024207910850650285472,0.67945216386504692085,0.00091608068548416085943,5.5666666666666664298,0.056377647640169947784,5.6145325135781689596,0.053673478535906121722,32.534735965951952607,0.9447541097849611047,0.33510692960071236656,0.01424189354941309514,0.00096321339966059268782,1.6851494873193315651e-05,0.049091205910031583681,0.00026746645656084973123,0.29831422358718973075,124460.0,30.0,1.8649844589999702293,6673514.055271920748,'0.1.0','6bbaa82','Release','GNU 12.2.0','vm',replace('{\n  "mu": 0.23337557289075134,\n  "mu_err": 0.014238010469155059,\n  "n1": 0.1113263386288625,\n  "n1_err": 0.016445863054187698,\n  "n2": -0.11727958434726295,\n  "n2_err": 0.024207910850650285,\n  "phi": 0.67945216386504692,\n  "phi_err": 0.00091608068548416086,\n  "z": 5.5666666666666664,\n  "z_err": 0.056377647640169948,\n  "z_nr": 5.614532513578169,\n  "z_nr_err": 0.053673478535906122,\n  "p": 0.00096321339966059269,\n  "p_err": 1.6851494873193316e-05,\n  "sxx": -0.00092808903535710504,\n  "sxx_err": 1.9964542177980721e-05,\n  "syy": -0.001039415373985968,\n  "syy_err": 1.1308645509899182e-05,\n  "szz": -0.00092213578963870493,\n  "szz_err": 2.7722751746695336e-05,\n  "sxy": 0.00023337557289075138,\n  "sxy_err": 1.423801046915506e-05,\n  "syx": 0.0002315657883085541,\n  "syx_err": 1.4916282124283856e-05,\n  "ly": 4.7904422432078855,\n  "ly_err": 0.0064575635624608448,\n  "theta_av": 32.534735965951953,\n  "theta_av_err": 0.9447541097849611,\n  "s": 0.33510692960071237,\n  "s_err": 0.014241893549413095,\n  "ke": 1.6583668301131134e-05,\n  "ke_err": 5.1006910825315121e-07,\n  "inertial": 0.049091205910031584,\n  "inertial_err": 0.00026746645656084973,\n  "dissipation": 4.5110880144331813e-05,\n  "dissipation_err": 1.2740265489163636e-06,\n  "velocity_profile_max_deviation": 0.09373224659337337,\n  "velocity_profile_vx": [-0.48355753730898499, -0.4295662013019278, -0.2727010758529988, -0.14215243381103512, -0.055545310226979561, 0.0078283919038565769, 0.20994868820122276, 0.34373224659337337, 0.35241065975388119, 0.48085969803554024],\n  "preparation_steps": 109938\n}','\n',char(10)),'2026-12-17T08:12:01.086Z',0.2000000000000000111,0.50000132349431092304,'fixed_strain',1.6358686300000000457);
CREATE TABLE curves (
  q REAL NOT NULL,
  quantity TEXT NOT NULL,
  fit TEXT NOT NULL CHECK (fit IN ('fixed', 'free')),
  value REAL, error REAL,
  coefficient REAL, coefficient_error REAL,
  alpha REAL, alpha_error REAL,
  i_min REAL, i_max REAL,
  points INTEGER,
  reduced_chi2 REAL,
  PRIMARY KEY (q, quantity, fit)
);
CREATE INDEX tasks_by_state ON tasks(state, id);
CREATE INDEX tasks_by_parent ON tasks(parent_id);
CREATE INDEX attempts_by_task ON attempts(task_id);
CREATE VIEW results_full AS
  SELECT t.id AS task_id, t.q AS q, t.inertial_number AS inertial, t.seed AS seed, r.*
  FROM results r JOIN tasks t ON t.id = r.task_id;
CREATE VIEW results_by_point AS
  SELECT t.q AS q, t.inertial_number AS inertial, count(*) AS seeds,
    avg(r.mu) AS mu, sqrt(sum(r.mu_err * r.mu_err)) / count(*) AS mu_err,
    avg(r.n1) AS n1, sqrt(sum(r.n1_err * r.n1_err)) / count(*) AS n1_err,
    avg(r.n2) AS n2, sqrt(sum(r.n2_err * r.n2_err)) / count(*) AS n2_err,
    avg(r.phi) AS phi, sqrt(sum(r.phi_err * r.phi_err)) / count(*) AS phi_err,
    avg(r.z) AS z, sqrt(sum(r.z_err * r.z_err)) / count(*) AS z_err,
    avg(r.z_nr) AS z_nr, sqrt(sum(r.z_nr_err * r.z_nr_err)) / count(*) AS z_nr_err,
    avg(r.theta_av) AS theta_av, sqrt(sum(r.theta_av_err * r.theta_av_err)) / count(*) AS theta_av_err,
    avg(r.s) AS s, sqrt(sum(r.s_err * r.s_err)) / count(*) AS s_err
  FROM results r JOIN tasks t ON t.id = r.task_id
  GROUP BY t.q, t.inertial_number;
CREATE VIEW curves_fixed AS
  SELECT q, quantity, value, error, coefficient, alpha, points, reduced_chi2
  FROM curves WHERE fit = 'fixed';
COMMIT;
PRAGMA user_version = 3;
