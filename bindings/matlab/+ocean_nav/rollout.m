function [track, summary] = rollout(field, mission, controller, forecast)
%OCEAN_NAV.ROLLOUT Flies a built-in controller on MISSION through FIELD (ocean_nav_rollout).
%   [track, summary] = ocean_nav.rollout(field, mission, 'compensating')
%   [track, summary] = ocean_nav.rollout(field, mission, 'compensating', forecast) lets the
%   controller decide on the field FORECAST (e.g. from ocean_nav.forecast) while the glider
%   flies, and is measured, in FIELD (ocean_nav_rollout_forecast).
%   CONTROLLER is 'straight' (0), 'compensating' (1), 'ilqr_mpc' (2) or 'time_optimal' (3). TRACK is a table-like struct of column
%   vectors t_s, x_m, y_m, heading_rad, turn_rate_radps, current_u_mps, current_v_mps;
%   SUMMARY has outcome (OceanNavOutcome code), time_cost_s, step_cost, steps, path_length_m, ...
%   A start or goal on land raises 'ocean_nav:ON_LAND'.
if nargin < 3
    controller = 'compensating';
end
if ischar(controller) || isstring(controller)
    code = find(strcmpi(char(controller), {'straight', 'compensating', 'ilqr_mpc', 'time_optimal'})) - 1;
    if isempty(code)
        error('ocean_nav:INVALID_ARGUMENT', 'controller is ''straight'', ''compensating'', ''ilqr_mpc'' or ''time_optimal''');
    end
else
    code = controller;
end
% One point per step plus the final state; the library reports the size if it needs more.
capacity = floor(mission.time_limit_s / mission.dt_s) + 2;
needed = libpointer('uint64Ptr', uint64(0));
out = libstruct('OceanNavRolloutSummary');
zero = struct('t_s', 0, 'x_m', 0, 'y_m', 0, 'heading_rad', 0, 'turn_rate_radps', 0, ...
    'current_u_mps', 0, 'current_v_mps', 0);
for attempt = 1:2
    points = ocean_nav.struct_buffer('OceanNavTrajectoryPoint', zero, capacity);
    if nargin < 4 || isempty(forecast)
        status = calllib('ocean_nav', 'ocean_nav_rollout', field.Pointer, mission, int32(code), points, ...
            uint64(capacity), needed, out);
    else
        status = calllib('ocean_nav', 'ocean_nav_rollout_forecast', field.Pointer, forecast.Pointer, mission, ...
            int32(code), points, uint64(capacity), needed, out);
    end
    if status ~= 3                                       % OCEAN_NAV_STATUS_BUFFER_TOO_SMALL
        break
    end
    capacity = double(needed.Value);
end
ocean_nav.check(status, 'ocean_nav_rollout');
track = ocean_nav.read_struct_buffer(points, double(needed.Value), fieldnames(zero));
summary = get(out);
end
