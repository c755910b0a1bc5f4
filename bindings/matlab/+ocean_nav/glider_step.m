function [next, A, B, medium] = glider_step(field, state, turn_rate_radps, t_s, dt_s, params)
%OCEAN_NAV.GLIDER_STEP One step of the glider through FIELD (ocean_nav_glider_step).
%   [next, A, B, medium] = ocean_nav.glider_step(field, [x_m y_m heading_rad], u, t_s, dt_s)
%   next is [x_m y_m heading_rad] after dt_s; A = d next / d state (3x3); B = d next / d u
%   (3x1, zero when the command saturates); medium the OceanNavMedium code reached.
%   PARAMS (optional) comes from ocean_nav.glider_params.
if nargin < 6
    params = ocean_nav.glider_params();
end
s = struct('x_m', state(1), 'y_m', state(2), 'heading_rad', state(3));
out = libstruct('OceanNavState');
a = libpointer('doublePtr', zeros(1, 9));
b = libpointer('doublePtr', zeros(1, 3));
m = libpointer('int32Ptr', int32(-1));
status = calllib('ocean_nav', 'ocean_nav_glider_step', field.Pointer, params, s, turn_rate_radps, t_s, dt_s, ...
    out, a, b, m);
ocean_nav.check(status, 'ocean_nav_glider_step');
next = [out.x_m, out.y_m, out.heading_rad];
A = reshape(a.Value, 3, 3)';           % the library writes row-major
B = b.Value(:);
medium = m.Value;
end
