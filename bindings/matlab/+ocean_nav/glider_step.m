function [next, A, B, medium] = glider_step(field, state, turn_rate_radps, t_s, dt_s, params)
%OCEAN_NAV.GLIDER_STEP One step of the glider through FIELD (ocean_nav_glider_step).
%   [next, A, B, medium] = ocean_nav.glider_step(field, [x_m y_m heading_rad], u, t_s, dt_s)
%   next is [x_m y_m heading_rad] after dt_s; A = d next / d state (3x3); B = d next / d u
%   (3x1, zero when the command saturates); medium the OceanNavMedium code reached.
%   PARAMS (optional) comes from ocean_nav.glider_params.
%   Many vehicles at once (ocean_nav_glider_step_batch): STATE N x 3, U and T_S N-vectors (or
%   scalars); then next is N x 3, A 3 x 3 x N, B 3 x N and medium N x 1.
if nargin < 6
    params = [];
end
if size(state, 1) == 1 && numel(state) == 3 && isscalar(turn_rate_radps) && isscalar(t_s)
    [next, A, B, medium] = ocean_nav_mex('glider_step', field.Handle, params, state, turn_rate_radps, t_s, dt_s);
else
    [next, A, B, medium] = ocean_nav_mex('glider_step_batch', field.Handle, params, state, turn_rate_radps, t_s, dt_s);
end
end
