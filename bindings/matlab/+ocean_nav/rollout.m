function [track, summary] = rollout(field, mission, controller, forecast)
%OCEAN_NAV.ROLLOUT Flies a built-in controller on MISSION through FIELD (ocean_nav_rollout).
%   [track, summary] = ocean_nav.rollout(field, mission, 'compensating')
%   [track, summary] = ocean_nav.rollout(truth, mission, 'ilqr_mpc', forecast)
%   CONTROLLER is 'straight' (0), 'compensating' (1), 'ilqr_mpc' (2) or 'time_optimal' (3).
%   FORECAST (optional, an ocean_nav.Field such as ocean_nav.forecast makes) is what the
%   controller decides on while the glider flies FIELD (ocean_nav_rollout_forecast).
%   TRACK is a struct of column vectors t_s, x_m, y_m, heading_rad, turn_rate_radps,
%   current_u_mps, current_v_mps; SUMMARY has outcome (OceanNavOutcome code), time_cost_s,
%   step_cost, steps, path_length_m, ... A start or goal on land raises 'ocean_nav:ON_LAND'.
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
if nargin < 4
    [track, summary] = ocean_nav_mex('rollout', field.Handle, mission, code);
elseif isempty(forecast)
    [track, summary] = ocean_nav_mex('rollout_forecast', field.Handle, [], mission, code);
else
    [track, summary] = ocean_nav_mex('rollout_forecast', field.Handle, forecast.Handle, mission, code);
end
end
