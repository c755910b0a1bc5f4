% Flies a glider across the paper's vortex pattern with both built-in controllers and shows how
% errors come back. Run from bindings/matlab (or add it to the path) after building the MEX gateway
% (ocean_nav.build_mex; see README.md).
ocean_nav.init();
fprintf('ocean-nav %s\n', ocean_nav.version());

field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6, ...
    'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));

s = field.sample(2000, 1500, 600);
fprintf('current at (2000 m, 1500 m, 600 s): u = %.3f m/s, v = %.3f m/s, medium %d\n', s.u_mps, s.v_mps, s.medium);

[next, A, B] = ocean_nav.glider_step(field, [500 500 0], 0.01, 0, 20);
fprintf('one step: (%.1f, %.1f) heading %.3f rad; dnext/du = [%.1f %.1f %.1f]\n', next, B);

mission = ocean_nav.mission_options('start_x_m', 500, 'start_y_m', 500, 'goal_x_m', 4500, 'goal_y_m', 4200);
for controller = {'straight', 'compensating'}
    [track, summary] = ocean_nav.rollout(field, mission, controller{1});
    fprintf('%-12s outcome %d  time %7.1f s  steps %4d  end (%.0f, %.0f)\n', controller{1}, summary.outcome, ...
        summary.time_cost_s, summary.steps, track.x_m(end), track.y_m(end));
end

% The physical limit: no controller arrives sooner than the minimum travel time.
t_star = ocean_nav.min_travel_time(field, [500 500], [4500 4200], mission.speed_mps, 0, ...
    ocean_nav.min_travel_time_options('goal_radius_m', mission.goal_radius_m));
fprintf('minimum travel time %.0f s\n', t_star);

% Plan with iLQR, then fly the plan receding-horizon, re-planning from each measured state.
[waypoints, summary] = ocean_nav.plan(field, [500 500 0], [4500 4200]);
fprintf('iLQR plan: %d waypoints, arrives at %.0f s after %d iterations\n', numel(waypoints.t_s), ...
    summary.arrival_time_s, summary.iterations);
planner = ocean_nav.Planner(field, ocean_nav.plan_options('horizon_steps', uint32(150)));
state = [500 500 0];
t = 0;
while hypot(state(1) - 4500, state(2) - 4200) > 100 && t < 6000
    u = planner.next_control(state, t, [4500 4200]);
    state = ocean_nav.glider_step(field, state, u, t, 20);
    t = t + 20;
end
fprintf('receding horizon: at (%.0f, %.0f) after %.0f s\n', state(1), state(2), t);
clear planner

try
    ocean_nav.rollout(field, ocean_nav.mission_options('start_x_m', 3800, 'start_y_m', 1200, ...
        'goal_x_m', 4500, 'goal_y_m', 4200));
catch err
    fprintf('start on the island -> %s: %s\n', err.identifier, err.message);
end

clear field   % releases the field (ocean_nav_field_free)

% The learned policy, closed loop (models/policy.onnx once trained; here the test fixture works
% too). ONNX Runtime comes from ORT_DYLIB_PATH; without it the built-in backend runs the model.
model = fullfile(fileparts(mfilename('fullpath')), '..', '..', 'models', 'policy.onnx');
if isfile(model)
    if isempty(getenv('ORT_DYLIB_PATH'))
        fprintf('ORT_DYLIB_PATH not set: the policy runs on the built-in backend\n');
        policy = ocean_nav.Policy(model, 'backend', 'builtin');
    else
        policy = ocean_nav.Policy(model);
    end
    agent = ocean_nav.Agent(policy);
    field = ocean_nav.Field.analytic('vortex');
    state = [800 900 0];
    t = 0;
    while hypot(state(1) - 4200, state(2) - 4000) > 100 && t < 6000
        u = agent.act(field, state, [4200 4000], t);
        state = ocean_nav.glider_step(field, state, u, t, policy.Info.dt_s);
        t = t + policy.Info.dt_s;
    end
    fprintf('policy: at (%.0f, %.0f) after %.0f s\n', state(1), state(2), t);
    clear agent policy field
end

% Real ocean data: NOAA's WCOFS ROMS output off Oregon (lat/lon <-> plane metres).
data = getenv('OCEAN_NAV_WCOFS');
if isempty(data)
    data = fullfile(fileparts(mfilename('fullpath')), '..', '..', '..', 'shared', 'data', 'ocean', 'WCOFS_subset.nc');
end
if isfile(data)
    field = ocean_nav.Field.load_netcdf(data);
    info = field.info();
    [x, y] = field.lonlat_to_xy(-124.5, 44.5);
    s = field.sample(x, y, 3600);
    fprintf('WCOFS: %d x %d cells of %.0f m, %d steps; at 44.5 N 124.5 W: u = %.3f, v = %.3f m/s\n', ...
        info.nx, info.ny, info.cell_size_m, info.time_steps, s.u_mps, s.v_mps);
    clear field
end
