function [next, A, B, medium] = glider_step(field, state, turn_rate_radps, t_s, dt_s, params)
%OCEAN_NAV.GLIDER_STEP One step of the glider through FIELD (ocean_nav_glider_step).
%   [next, A, B, medium] = ocean_nav.glider_step(field, [x_m y_m heading_rad], u, t_s, dt_s)
%   next is [x_m y_m heading_rad] after dt_s; A = d next / d state (3x3); B = d next / d u
%   (3x1, zero when the command saturates); medium the OceanNavMedium code reached.
%   PARAMS (optional) comes from ocean_nav.glider_params.
if nargin < 6
    params = [];
end
[next, A, B, medium] = ocean_nav_mex('glider_step', field.Handle, params, state, turn_rate_radps, t_s, dt_s);
end
