function test_ocean_nav()
%TEST_OCEAN_NAV The +ocean_nav package's tests (GNU Octave and MATLAB). Run from any folder with
%bindings/matlab and the MEX gateway on the path; raises an error on the first failure.
%   Environment: OCEAN_NAV_WCOFS (path of WCOFS_subset.nc; NetCDF tests skipped when unset),
%   OCEAN_NAV_POLICY (an ONNX policy; default models/policy.onnx), ORT_DYLIB_PATH (ONNX Runtime:
%   the policy is also run through it when set; the built-in backend always).
tests = {@version_and_statuses, @uniform_field_sampling, @options_are_checked, @obstacles_are_land, ...
    @glider_step_closed_form_and_jacobian, @rollout_reaches, @plan_waypoints, @planner_receding_horizon, ...
    @min_travel_time_closed_form, @errors_and_handles, @netcdf_wcofs, @policy_and_agent, @export_round_trip, ...
    @batches_equal_single_calls, @field_from_arrays, @forecasts_and_rollout_forecast, @netcdf_series, ...
    @struct_sizes_and_memory_limit};
baseline = ocean_nav_mex('live_handles');
for k = 1:numel(tests)
    name = func2str(tests{k});
    tests{k}();
    live = ocean_nav_mex('live_handles');
    check(live == baseline, sprintf('%s leaked %d handles', name, live - baseline));
    fprintf('ok %s\n', name);
end
fprintf('all %d MATLAB binding tests passed\n', numel(tests));
end

function check(condition, message)
if ~condition
    error('ocean_nav_test:failed', '%s', message);
end
end

function check_error(fn, identifier)
try
    fn();
catch err
    check(strcmp(err.identifier, identifier), sprintf('expected %s, got %s: %s', identifier, err.identifier, err.message));
    return
end
error('ocean_nav_test:failed', 'expected an error %s, none raised', identifier);
end

function version_and_statuses()
v = ocean_nav.version();
parts = sscanf(v, '%d.%d.%d');
check(numel(parts) == 3 && all(parts(1:2)' == ocean_nav.abi_version()), ['version ' v]);
names = ocean_nav.status_names();
check(numel(names) == 20 && strcmp(names{20}, 'TOO_LARGE') && strcmp(names{1}, 'OK') && strcmp(names{13}, 'ON_LAND') && strcmp(names{15}, 'UNREACHABLE'), 'status names');
check(~isempty(ocean_nav_mex('status_str', 12)), 'status_str');
end

function uniform_field_sampling()
% A uniform current of 0.3 m/s towards 30 degrees: the same everywhere, no gradient.
field = ocean_nav.Field.analytic('uniform', 'peak_speed_mps', 0.3, 'direction_rad', pi / 6, 'perturbation', 0);
x = [100 2500; 4000 4900];
s = field.sample(x, x', 600);
check(isequal(size(s.u_mps), [2 2]) && isequal(size(s.jacobian_per_s), [2 2 4]), 'sample shapes');
check(all(abs(s.u_mps(:) - 0.3 * cos(pi / 6)) < 1e-12) && all(abs(s.v_mps(:) - 0.3 * sin(pi / 6)) < 1e-12), 'uniform current');
check(all(s.medium(:) == 0) && all(abs(s.jacobian_per_s(:)) < 1e-12), 'water, no gradient');
s = field.sample(-10, 100, 0);
check(s.medium == 2, 'outside the domain is medium 2');
% A vortex: the Jacobian agrees with central differences of the sampled current.
vortex = ocean_nav.Field.analytic('vortex');
h = 0.5;
c = vortex.sample(2100, 2700, 300);
e = vortex.sample([2100 + h, 2100 - h, 2100, 2100], [2700, 2700, 2700 + h, 2700 - h], 300);
fd = [(e.u_mps(1) - e.u_mps(2)) / (2 * h), (e.u_mps(3) - e.u_mps(4)) / (2 * h); ...
      (e.v_mps(1) - e.v_mps(2)) / (2 * h), (e.v_mps(3) - e.v_mps(4)) / (2 * h)];
check(max(abs(fd(:) - reshape(c.jacobian_per_s, [], 1))) < 1e-6, 'vortex Jacobian = finite differences');
check(field.info().is_geographic == 0 && isinf(field.info().t_max_s), 'analytic info');
end

function options_are_checked()
check_error(@() ocean_nav.plan_options('horizon_step', 3), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav_mex('plan_options_default', 1), 'ocean_nav:INVALID_ARGUMENT');
o = ocean_nav.plan_options('horizon_steps', 12);
o.not_a_field = 1;
field = ocean_nav.Field.analytic('uniform');
check_error(@() ocean_nav.plan(field, [500 500 0], [4500 4200], 0, o), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav.plan(field, [500 500 0], [4500 4200], 0, ocean_nav.plan_options('horizon_steps', -1)), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav.plan(field, [500 500 0], [4500 4200], 0, ocean_nav.plan_options('horizon_steps', 2.5)), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav.Field.load_netcdf('/nonexistent.nc', 'u_variable', repmat('u', 1, 64)), 'ocean_nav:INVALID_ARGUMENT');
n = ocean_nav.netcdf_options('u_variable', 'u_sur');
check(strcmp(n.u_variable, 'u_sur') && isnan(n.south_deg), 'netcdf options');
end

function obstacles_are_land()
field = ocean_nav.Field.analytic('vortex', 'obstacles', [ocean_nav.obstacle('circle', 3800, 1200, 250), ...
    ocean_nav.obstacle('rectangle', 0, 0, 300, 300)]);
s = field.sample([3800 3800 150 1000], [1200 1600 150 1000], 0);
check(isequal(double(s.medium(:))', [1 0 1 0]), 'circle and rectangle are land');
end

function glider_step_closed_form_and_jacobian()
u0 = 0.3;
field = ocean_nav.Field.analytic('uniform', 'peak_speed_mps', u0, 'direction_rad', 0, 'perturbation', 0);
params = ocean_nav.glider_params();
[next, A, B, medium] = ocean_nav.glider_step(field, [1000 1000 pi / 2], 0, 0, 20);
V = params.speed_mps;
check(max(abs(next - [1000 + u0 * 20, 1000 + V * 20, pi / 2])) < 1e-9 && medium == 0, 'straight step in a uniform current');
% Jacobians against central differences, in the vortex.
vortex = ocean_nav.Field.analytic('vortex');
x = [2000 1500 0.7];
u = 0.004;
[~, A, B] = ocean_nav.glider_step(vortex, x, u, 100, 20);
fd = zeros(3);
for j = 1:3
    d = zeros(1, 3);
    d(j) = 1e-4 * max(1, abs(x(j)));
    fd(:, j) = (ocean_nav.glider_step(vortex, x + d, u, 100, 20) - ocean_nav.glider_step(vortex, x - d, u, 100, 20))' / (2 * d(j));
end
fb = (ocean_nav.glider_step(vortex, x, u + 1e-6, 100, 20) - ocean_nav.glider_step(vortex, x, u - 1e-6, 100, 20))' / 2e-6;
check(max(abs(A(:) - fd(:))) < 1e-5 && max(abs(B - fb)) < 1e-3, 'step Jacobians = finite differences');
end

function rollout_reaches()
field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6);
mission = ocean_nav.mission_options('start_x_m', 500, 'start_y_m', 500, 'goal_x_m', 4500, 'goal_y_m', 4200);
[track, summary] = ocean_nav.rollout(field, mission, 'compensating');
check(summary.outcome == 0, sprintf('compensating outcome %d', summary.outcome));
check(numel(track.t_s) == double(summary.steps) + 1, 'one point per step plus the start');
check(hypot(track.x_m(end) - 4500, track.y_m(end) - 4200) <= mission.goal_radius_m + mission.speed_mps * mission.dt_s * 2, 'ends at the goal');
check(abs(track.t_s(1) - 0) < 1e-12 && all(diff(track.t_s) > 0), 'times increase');
check_error(@() ocean_nav.rollout(field, mission, 'sideways'), 'ocean_nav:INVALID_ARGUMENT');
end

function plan_waypoints()
field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6);
options = ocean_nav.plan_options();
[w, summary, status] = ocean_nav.plan(field, [500 500 0], [4500 4200], 0, options);
check(status == 0 && summary.plan_status == 0, sprintf('plan status %d', status));
n = numel(w.t_s);
check(n == double(summary.waypoint_count) && isfield(w, 'lat_deg') && isequal(size(w.x_m), [n 1]), 'waypoint columns');
check(all(w.heading_rad > -pi & w.heading_rad <= pi), 'headings wrapped to (-pi, pi]');
check(all(abs(w.turn_rate_radps) <= options.max_turn_rate_radps + 1e-12), 'turn rates within the limit');
k = double(summary.arrival_index) + 1;
check(hypot(w.x_m(k) - 4500, w.y_m(k) - 4200) <= options.goal_radius_m, 'arrival waypoint inside the goal radius');
check(abs(w.t_s(k) - summary.arrival_time_s) < 1e-9 && all(isnan(w.lat_deg)), 'arrival time; not geographic');
end

function planner_receding_horizon()
field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6);
planner = ocean_nav.Planner(field, ocean_nav.plan_options('horizon_steps', 150));
[w, summary, status] = planner.solve([500 500 0], [4500 4200], 0);
check(any(status == [0 13 14]) && numel(w.t_s) == double(summary.waypoint_count), 'solve');
state = [500 500 0];
t = 0;
while hypot(state(1) - 4500, state(2) - 4200) > 100 && t < 6000
    u = planner.next_control(state, t, [4500 4200]);
    state = ocean_nav.glider_step(field, state, u, t, 20);
    t = t + 20;
end
check(hypot(state(1) - 4500, state(2) - 4200) <= 100, 'receding horizon reaches the goal');
stats = planner.mpc_stats();
check(stats.solves >= 2 && stats.iterations > 0, 'mpc stats count solves');
planner.reset();
check(planner.mpc_stats().solves == 0, 'reset clears the counters');
end

function min_travel_time_closed_form()
% Uniform current u0 along the start-goal line: T* = d / (V + u0).
u0 = 0.2;
V = 0.5;
field = ocean_nav.Field.analytic('uniform', 'peak_speed_mps', u0, 'direction_rad', 0, 'perturbation', 0);
[t_star, path, info] = ocean_nav.min_travel_time(field, [500 2500], [4500 2500], V, 0);
expected = 4000 / (V + u0);
check(abs(t_star - expected) / expected < 0.02, sprintf('T* %.1f s, closed form %.1f s', t_star, expected));
check(abs(path.x_m(1) - 500) < info.cell_size_x_m && abs(path.x_m(end) - 4500) < 2 * info.cell_size_x_m, 'path from start to goal');
end

function errors_and_handles()
field = ocean_nav.Field.analytic('vortex', 'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
try
    ocean_nav.rollout(field, ocean_nav.mission_options('start_x_m', 3800, 'start_y_m', 1200, 'goal_x_m', 4500, 'goal_y_m', 4200));
    error('ocean_nav_test:failed', 'start on land accepted');
catch err
    check(strcmp(err.identifier, 'ocean_nav:ON_LAND') && ~isempty(strfind(err.message, 'status 12')), err.message);
end
check(~isempty(ocean_nav.last_error()), 'last_error keeps the message');
h = field.Handle;
before = ocean_nav_mex('live_handles');
clear field                                          % the destructor frees the handle
check(ocean_nav_mex('live_handles') == before - 1, 'clearing a Field frees its handle');
check_error(@() ocean_nav_mex('field_info', h), 'ocean_nav:INVALID_ARGUMENT');       % freed
ocean_nav_mex('field_free', h);                                                       % twice: harmless
check_error(@() ocean_nav_mex('field_info', uint64(12345)), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav_mex('field_info', 1), 'ocean_nav:INVALID_ARGUMENT');
field = ocean_nav.Field.analytic('uniform');
planner = ocean_nav.Planner(field);
check_error(@() ocean_nav_mex('field_info', planner.Handle), 'ocean_nav:INVALID_ARGUMENT'); % wrong kind
check_error(@() ocean_nav_mex('no_such_command'), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav_mex('field_sample', field.Handle, [1 2], [1 2 3], 0), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav.Field.load_netcdf('/nonexistent/file.nc'), 'ocean_nav:FILE_NOT_FOUND');
end

function netcdf_wcofs()
path = getenv('OCEAN_NAV_WCOFS');
if isempty(path)
    fprintf('   (OCEAN_NAV_WCOFS not set: NetCDF test skipped)\n');
    return
end
field = ocean_nav.Field.load_netcdf(path);
info = field.info();
check(info.is_geographic == 1 && info.nx > 0 && info.time_steps > 0 && info.start_unix_s > 1e9, 'WCOFS info');
lon = linspace(info.lon_min_deg + 0.1, info.lon_max_deg - 0.1, 5);
lat = linspace(info.lat_min_deg + 0.1, info.lat_max_deg - 0.1, 5);
[x, y] = field.lonlat_to_xy(lon, lat);
[lon2, lat2] = field.xy_to_lonlat(x, y);
check(max(abs([lon2 - lon, lat2 - lat])) < 1e-9, 'lon/lat -> x/y -> lon/lat round trip');
[x0, y0] = field.lonlat_to_xy(info.reference_lon_deg, info.reference_lat_deg);
check(hypot(x0, y0) < 1e-6, 'the reference point is the origin');
% East of the reference by 0.1 degree: x > 0, y about 0.
[xe, ye] = field.lonlat_to_xy(info.reference_lon_deg + 0.1, info.reference_lat_deg);
expected = 0.1 * pi / 180 * 6378137 * cos(info.reference_lat_deg * pi / 180);
check(abs(xe - expected) / expected < 0.01 && abs(ye) < 100, 'an eastward offset');
s = field.sample(x, y, info.t_min_s);
water = s.medium == 0;
check(any(water) && all(isfinite(s.u_mps(water))) && all(abs(s.u_mps(water)) < 5), 'finite currents in water');
sub = ocean_nav.Field.load_netcdf(path, 'cell_size_m', 5000);
check(abs(sub.info().cell_size_m - 5000) < 1, 'resampled resolution');
end

function policy_and_agent()
model = getenv('OCEAN_NAV_POLICY');
if isempty(model)
    model = fullfile(fileparts(mfilename('fullpath')), '..', '..', '..', 'models', 'policy.onnx');
end
backends = {'builtin'};
if ~isempty(getenv('ORT_DYLIB_PATH'))
    backends{end + 1} = 'onnx_runtime';
end
field = ocean_nav.Field.analytic('vortex');
decisions = {};
for b = 1:numel(backends)
    policy = ocean_nav.Policy(model, 'backend', backends{b});
    K = double(policy.Info.num_actions);
    check(numel(policy.TurnRates) == K && policy.Info.dt_s > 0, 'policy info');
    [patch, vehicle] = policy.observe(field, [800 900 0], [4200 4000], 0);
    p = double(policy.Info.patch_size);
    check(isequal(size(patch), [3 p p]) && numel(vehicle) == double(policy.Info.vehicle_features) && isa(patch, 'single'), 'observation shapes');
    agent = ocean_nav.Agent(policy);
    [u, probabilities] = agent.act(field, [800 900 0], [4200 4000], 0);
    % The greedy command: the most probable turn rate (decode "argmax"), or the
    % probability-weighted mean (decode "expectation", the shipped model's).
    [~, best] = max(probabilities);
    rates = double(policy.TurnRates(:)');
    check(abs(sum(probabilities) - 1) < 1e-5 && (abs(rates(best) - u) < 1e-12 || abs(sum(double(probabilities(:)') .* rates) - u) < 1e-6), 'greedy action is the decoded turn rate');
    decisions{end + 1} = probabilities; %#ok<AGROW>
    batch = ocean_nav.Agent(policy, 'vehicle_count', 2);
    [us, ps] = batch.act_batch(field, [800 900 0; 800 900 0], [4200 4000; 4200 4000], 0);
    check(isequal(size(us), [2 1]) && isequal(size(ps), [2 K]) && max(abs(ps(1, :) - probabilities)) < 1e-5, 'batch = single');
    clear agent batch policy
end
if numel(decisions) == 2
    check(max(abs(decisions{1} - decisions{2})) < 1e-4, 'built-in and ONNX Runtime agree');
end
end

function export_round_trip()
path = getenv('OCEAN_NAV_WCOFS');
if isempty(path)
    fprintf('   (OCEAN_NAV_WCOFS not set: export test skipped)\n');
    return
end
field = ocean_nav.Field.load_netcdf(path);
[x0, y0] = field.lonlat_to_xy(-124.60, 44.60);
[x1, y1] = field.lonlat_to_xy(-124.57, 44.62);
[w, ~, status] = ocean_nav.plan(field, [x0 y0 0], [x1 y1], 0, ocean_nav.plan_options('speed_mps', 0.5, 'dt_s', 60, ...
    'horizon_steps', 150, 'goal_radius_m', 200));
check(any(status == [0 13 14]) && all(isfinite(w.lat_deg)), 'a geographic plan');
% GeoJSON: the Point features carry every waypoint.
g = jsondecode(ocean_nav.export_route(w, 'geojson'));
points = g.features(2:end);
check(numel(points) == numel(w.t_s), 'one Point feature per waypoint');
lonlat = cell2mat(arrayfun(@(f) f.geometry.coordinates(:)', points, 'UniformOutput', false));
check(max(abs(lonlat(:, 1) - w.lon_deg)) < 1e-12 && max(abs(lonlat(:, 2) - w.lat_deg)) < 1e-12, 'GeoJSON lon/lat');
check(max(abs(arrayfun(@(f) f.properties.heading_rad, points) - w.heading_rad)) < 1e-12, 'GeoJSON headings');
% CSV through a file, read back with the numbers of every column.
csv = [tempname() '.csv'];
ocean_nav.export_route(w, 'csv', 'path', csv);
text = fileread(csv);
delete(csv);
lines = strsplit(strtrim(text), sprintf('\n'));
check(strcmp(lines{1}, 't_s,time_utc,unix_time_s,x_m,y_m,heading_rad,turn_rate_radps,lat_deg,lon_deg'), lines{1});
check(numel(lines) == numel(w.t_s) + 1, 'one CSV row per waypoint');
row = strsplit(lines{end}, ',');
check(abs(str2double(row{4}) - w.x_m(end)) < 1e-9 && abs(str2double(row{9}) - w.lon_deg(end)) < 1e-12, 'CSV values');
% Slocum: DDMM.MMMM of the last waypoint.
ma = ocean_nav.export_route(w, 'slocum', 'min_spacing_m', 500);
check(strncmp(ma, 'behavior_name=goto_list', 23), 'goto list header');
last = regexp(ma, '(-?\d+\.\d{4}) (-?\d+\.\d{4}) #[^\n]*\n<end:waypoints>', 'tokens', 'once');
ddmm = @(v) sign(v) .* (fix(abs(v) / 100) + mod(abs(v), 100) / 60);
check(abs(ddmm(str2double(last{1})) - w.lon_deg(end)) < 1e-5 && abs(ddmm(str2double(last{2})) - w.lat_deg(end)) < 1e-5, 'Slocum DDMM');
% A rollout track, through its field.
mission = ocean_nav.mission_options('start_x_m', x0, 'start_y_m', y0, 'goal_x_m', x1, 'goal_y_m', y1, 'speed_mps', 0.5, ...
    'dt_s', 60, 'time_limit_s', 9000, 'goal_radius_m', 200);
track = ocean_nav.rollout(field, mission, 'compensating');
t = jsondecode(ocean_nav.export_route(track, 'geojson', 'field', field));
check(numel(t.features) == numel(track.t_s) + 1, 'track GeoJSON');
check_error(@() ocean_nav.export_route(w, 'kml'), 'ocean_nav:INVALID_ARGUMENT');
plane = ocean_nav.Field.analytic('uniform');
[wp, ~] = ocean_nav.plan(plane, [500 500 0], [1500 900]);
check_error(@() ocean_nav.export_route(wp, 'geojson'), 'ocean_nav:UNSUPPORTED');
check(~isempty(ocean_nav.export_route(wp, 'csv')), 'CSV of a plane plan');
end

function batches_equal_single_calls()
% Each batched call equals the single-point call point by point (the same numbers, exactly).
vortex = ocean_nav.Field.analytic('vortex', 'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
x = [100 900 2100 3800 4700 -50];
y = [4000 300 2700 1200 2500 10];
t = [0 60 300 900 1800 0];
b = ocean_nav_mex('field_sample_batch', vortex.Handle, x, y, t);
for k = 1:numel(x)
    s = ocean_nav_mex('field_sample', vortex.Handle, x(k), y(k), t(k));
    check(isequal([s.medium s.u_mps s.v_mps s.du_dx_per_s s.du_dy_per_s s.dv_dx_per_s s.dv_dy_per_s], ...
        [b.medium(k) b.u_mps(k) b.v_mps(k) b.du_dx_per_s(k) b.du_dy_per_s(k) b.dv_dx_per_s(k) b.dv_dy_per_s(k)]), ...
        sprintf('sample batch point %d', k));
end
check(isequal(double(b.medium(:))', [0 0 0 1 0 2]), 'batch media: water, land, outside');
s = vortex.sample(x, y, 300);          % scalar time broadcast
check(isequal(size(s.u_mps), [1 6]) && s.u_mps(3) == ocean_nav_mex('field_sample', vortex.Handle, x(3), y(3), 300).u_mps, 'broadcast time');
check_error(@() ocean_nav_mex('field_sample_batch', vortex.Handle, [1 NaN], [1 2], 0), 'ocean_nav:INVALID_ARGUMENT');
% Glider steps of 4 vehicles against 4 single steps.
states = [2000 1500 0.7; 500 500 0; 3000 4000 -2; 3700 1100 1];
u = [0.004; -0.01; 0.2; 0];
ts = [100; 0; 500; 20];
params = ocean_nav.glider_params();
[next, A, B, medium] = ocean_nav.glider_step(vortex, states, u, ts, 20, params);
check(isequal(size(next), [4 3]) && isequal(size(A), [3 3 4]) && isequal(size(B), [3 4]) && isequal(size(medium), [4 1]), 'batch step shapes');
for k = 1:4
    [n1, A1, B1, m1] = ocean_nav.glider_step(vortex, states(k, :), u(k), ts(k), 20, params);
    check(isequal(n1, next(k, :)) && isequal(A1, A(:, :, k)) && isequal(B1, B(:, k)) && m1 == medium(k), sprintf('step batch vehicle %d', k));
end
check(all(B(:, 3) == 0), 'a saturated command has no control Jacobian');
check_error(@() ocean_nav.glider_step(vortex, states, u, ts, -1), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav.glider_step(vortex, states(:, 1:2), u, ts, 20), 'ocean_nav:INVALID_ARGUMENT');
end

function field_from_arrays()
% An x/y grid in metres with u = 1e-4 * x and v = 0.1 - 1e-4 * t: linear in x and in time,
% so the bilinear sample and its gradient are exact between the nodes (up to the float32 the
% field stores).
x = 0:200:4000;
y = 1000:200:3000;
times = 1.7e9 + [0 3600];
[X, ~, T] = ndgrid(x, y, times - times(1));
u = 1e-4 * X;
v = 0.1 - 1e-6 * T + 0 * X;
mask = true(numel(x), numel(y));
mask(1:3, 1:3) = false;                      % land in the south-west corner
field = ocean_nav.Field.from_arrays(x, y, times, u, v, 'grid', 1, 'water_mask', mask);
info = field.info();
check(info.nx == numel(x) && info.ny == numel(y) && info.time_steps == 2 && abs(info.start_unix_s - times(1)) < 1e-6, 'array field info');
check(abs(info.x_min_m - 0) < 1e-9 && abs(info.y_min_m - 1000) < 1e-9 && abs(info.cell_size_m - 200) < 1e-9, 'array field extent');
s = field.sample([1234 3000], [2345 1500], [1800 900]);
check(max(abs(s.u_mps - 1e-4 * [1234 3000])) < 1e-6 && max(abs(s.v_mps - (0.1 - 1e-6 * [1800 900]))) < 1e-6, 'array field values');
check(all(abs(squeeze(s.jacobian_per_s(1, 1, :)) - 1e-4) < 1e-8), 'array field gradient');
check(field.sample(100, 1100, 0).medium == 1 && field.sample(4100, 1100, 0).medium == 2, 'array field land and outside');
check_error(@() ocean_nav.Field.from_arrays(x, y, times, u(:, :, 1), v, 'grid', 1), 'ocean_nav:GRID_MISMATCH');
check_error(@() ocean_nav.Field.from_arrays(x, y, times, u, v, 'grid', 1, 'no_such_option', 1), 'ocean_nav:INVALID_ARGUMENT');
check_error(@() ocean_nav_mex('field_new_from_arrays', ocean_nav.array_field_options('grid', 1), x, y, times, u, v(1:end - 1)), ...
    'ocean_nav:INVALID_ARGUMENT');
% A lon/lat grid (the default) is geographic: the plane's origin is its centre.
lon = -125:0.1:-124;
lat = 44:0.1:45;
[LON, ~] = ndgrid(lon, lat);
geo = ocean_nav.Field.from_arrays(lon, lat, times(1), 0.2 + 0 * LON, 0 * LON);
gi = geo.info();
check(gi.is_geographic == 1 && abs(gi.reference_lon_deg + 124.5) < 1e-9 && abs(gi.reference_lat_deg - 44.5) < 1e-9, 'lon/lat array field');
[x0, y0] = geo.lonlat_to_xy(-124.5, 44.5);
check(hypot(x0, y0) < 1e-6, 'its reference is the origin');
g = geo.sample(x0 + 1000, y0 - 2000, 0);
% (eastward on the plane up to the turn of the meridians away from the reference: < 1e-3 rad)
check(g.medium == 0 && abs(hypot(g.u_mps, g.v_mps) - 0.2) < 1e-6 && abs(g.v_mps) < 2e-4, 'a uniform lon/lat current');
end

function forecasts_and_rollout_forecast()
truth = ocean_nav.Field.analytic('double_gyre', 'peak_speed_mps', 0.4, 'period_s', 3600);
o = ocean_nav.forecast_options('persistence', 'issue_time_s', 600);
check(o.kind == 0 && o.issue_time_s == 600 && o.eddy_modes > 0, 'forecast options');
check_error(@() ocean_nav.forecast_options('guess'), 'ocean_nav:INVALID_ARGUMENT');
f = ocean_nav.forecast(truth, 'persistence', 'issue_time_s', 600);
x = [300 1200 2500 3900 4800];
y = [4500 2000 2500 700 100];
at_issue = truth.sample(x, y, 600);
for t = [0 600 1800 7200]
    s = f.sample(x, y, t);
    check(max(abs([s.u_mps - at_issue.u_mps, s.v_mps - at_issue.v_mps])) < 1e-9, sprintf('persistence at t = %g is the truth at the issue time', t));
end
later = truth.sample(x, y, 1800);
check(max(abs(later.u_mps - at_issue.u_mps)) > 1e-3, 'the truth itself changes (the check above can fail)');
lag = ocean_nav.forecast(truth, 'lag', 'lag_s', 900);
s = lag.sample(x, y, 1800);
before = truth.sample(x, y, 900);
check(max(abs([s.u_mps - before.u_mps, s.v_mps - before.v_mps])) < 1e-9, 'a lag forecast is the truth lag_s earlier');
check_error(@() ocean_nav.forecast(truth, 9), 'ocean_nav:INVALID_ARGUMENT');               % no such kind
% Rollouts: no forecast ([]) is the truth itself; with a forecast the glider still flies the truth.
mission = ocean_nav.mission_options('start_x_m', 500, 'start_y_m', 500, 'goal_x_m', 4500, 'goal_y_m', 4200);
[t0, s0] = ocean_nav.rollout(truth, mission, 'compensating');
[t1, s1] = ocean_nav.rollout(truth, mission, 'compensating', []);
check(isequal(t0, t1) && isequal(s0, s1), 'rollout_forecast without a forecast = rollout');
eddies = ocean_nav.forecast(truth, 'eddies', 'eddy_amplitude_mps', 0.3, 'seed', 7);
[t2, s2] = ocean_nav.rollout(truth, mission, 'compensating', eddies);
check(~isequal(t2.x_m, t0.x_m), 'a wrong forecast changes the track');
c = truth.sample(t2.x_m, t2.y_m, t2.t_s);
check(max(abs([c.u_mps - t2.current_u_mps; c.v_mps - t2.current_v_mps])) < 1e-9, 'the track records the truth''s currents');
check(s2.steps == numel(t2.t_s) - 1, 'forecast rollout summary');
clear truth                                  % a forecast keeps its truth alive
s = f.sample(x, y, 0);
check(max(abs(s.u_mps - at_issue.u_mps)) < 1e-9, 'a forecast outlives its truth handle');
end

function netcdf_series()
path = getenv('OCEAN_NAV_WCOFS');
if isempty(path)
    fprintf('   (OCEAN_NAV_WCOFS not set: NetCDF series test skipped)\n');
    return
end
one = ocean_nav.Field.load_netcdf(path, 'cell_size_m', 4000);
series = ocean_nav.load_netcdf_series({path}, 'cell_size_m', 4000);
a = one.info();
b = series.info();
check(isequaln(a, b), 'a series of one file = that file');
x = linspace(a.x_min_m, a.x_max_m, 7);
y = linspace(a.y_min_m, a.y_max_m, 7);
check(isequal(one.sample(x, y, a.t_min_s), series.sample(x, y, b.t_min_s)), 'the same currents');
[d, name] = fileparts(path);
pattern = ocean_nav.load_netcdf_series(fullfile(d, [name(1:end - 1) '?.nc']), 'cell_size_m', 4000);
check(isequaln(pattern.info(), a), 'a pattern');
check_error(@() ocean_nav.load_netcdf_series({path, path}), 'ocean_nav:GRID_MISMATCH');   % times overlap
check_error(@() ocean_nav.load_netcdf_series({path, '/nonexistent/day2.nc'}), 'ocean_nav:FILE_NOT_FOUND');
% The batched lon/lat conversions equal the single-point ones; points beyond reach are NaN.
lon = [a.lon_min_deg + 0.2, a.reference_lon_deg, a.lon_max_deg - 0.2, a.reference_lon_deg + 120];
lat = [a.lat_min_deg + 0.2, a.reference_lat_deg, a.lat_max_deg - 0.2, a.reference_lat_deg];
[bx, by, st] = one.lonlat_to_xy(lon, lat);
check(isequal(st, [0 0 0 11]) && all(isnan([bx(4) by(4)])), 'a point 120 degrees away is OUTSIDE_DOMAIN');
for k = 1:3
    [sx, sy] = ocean_nav_mex('field_lonlat_to_xy', one.Handle, lon(k), lat(k));
    [slon, slat] = ocean_nav_mex('field_xy_to_lonlat', one.Handle, bx(k), by(k));
    [blon, blat] = one.xy_to_lonlat(bx(k), by(k));
    check(sx == bx(k) && sy == by(k) && slon == blon && slat == blat, sprintf('lon/lat batch point %d', k));
end
check_error(@() one.lonlat_to_xy(lon, lat), 'ocean_nav:OUTSIDE_DOMAIN');
end

function struct_sizes_and_memory_limit()
% The gateway was compiled with the library's struct layouts.
names = {'OceanNavGliderParams', 'OceanNavAnalyticOptions', 'OceanNavFieldInfo', 'OceanNavMissionOptions', ...
    'OceanNavNetcdfOptions', 'OceanNavPlanOptions', 'OceanNavPolicyOptions', 'OceanNavPolicyInfo', ...
    'OceanNavAgentOptions', 'OceanNavMinTravelTimeOptions', 'OceanNavMinTravelTimeInfo'};
for k = 1:numel(names)
    [n, mine] = ocean_nav.struct_size(names{k});
    check(isa(n, 'uint32') && n > 4 && n == mine, sprintf('%s: library %d bytes, gateway %d', names{k}, n, mine));
end
check_error(@() ocean_nav.struct_size('OceanNavNoSuchThing'), 'ocean_nav:INVALID_ARGUMENT');
default = ocean_nav.memory_limit();
check(isa(default, 'uint64') && default == uint64(4) * 1024^3, 'the default memory limit is 4 GiB');
check(ocean_nav.memory_limit(2^21) == 2^21, 'set and read back');
field = ocean_nav.Field.analytic('uniform');
o = ocean_nav.plan_options('horizon_steps', 5000);   % a workspace of about 5 MB
try
    ocean_nav.plan(field, [500 500 0], [4500 4200], 0, o);
    raised = '';
catch err
    raised = err.identifier;
end
ocean_nav.memory_limit(default);
check(strcmp(raised, 'ocean_nav:TOO_LARGE'), ['a 5000-step plan under a 2 MiB limit: ' raised]);
check_error(@() ocean_nav.memory_limit(1000), 'ocean_nav:INVALID_ARGUMENT');
check(ocean_nav.memory_limit() == default, 'restored');
end
