function [waypoints, summary, status] = plan(field, start, goal, start_time_s, options)
%OCEAN_NAV.PLAN Plans a glider path by control-limited iLQR (ocean_nav_plan).
%   [waypoints, summary, status] = ocean_nav.plan(field, [x_m y_m heading_rad], [goal_x_m goal_y_m])
%   [...] = ocean_nav.plan(field, start, goal, start_time_s, options)   % options: ocean_nav.plan_options
%   WAYPOINTS is a struct of column vectors, one row per waypoint (t_s, unix_time_s, x_m, y_m,
%   heading_rad in (-pi, pi], turn_rate_radps, lat_deg, lon_deg, medium); struct2table makes
%   it a table. STATUS is 0 when the plan reaches the goal, 13 (NOT_CONVERGED) or 14
%   (UNREACHABLE) when the best plan found does not: those are returned, not raised. Bad input
%   (start on land, NaN) raises 'ocean_nav:<STATUS>'.
if nargin < 4 || isempty(start_time_s)
    start_time_s = 0;
end
if nargin < 5
    options = [];
end
[waypoints, summary, status] = ocean_nav_mex('plan', field.Handle, start, start_time_s, goal, options);
end
