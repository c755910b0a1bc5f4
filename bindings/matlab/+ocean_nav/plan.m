function [waypoints, summary, status] = plan(field, start, goal, start_time_s, options)
%OCEAN_NAV.PLAN Plans a glider path by control-limited iLQR (ocean_nav_plan).
%   [waypoints, summary, status] = ocean_nav.plan(field, [x_m y_m heading_rad], [goal_x_m goal_y_m])
%   [...] = ocean_nav.plan(field, start, goal, start_time_s, options)   % options: ocean_nav.plan_options
%   WAYPOINTS is a struct of column vectors (t_s, unix_time_s, x_m, y_m, heading_rad,
%   turn_rate_radps, lat_deg, lon_deg, medium). STATUS is 0 when the plan reaches the goal, 13
%   (NOT_CONVERGED) or 14 (UNREACHABLE) when the best plan found does not: those are returned,
%   not raised. Bad input (start on land, NaN) raises 'ocean_nav:<STATUS>'.
if nargin < 4 || isempty(start_time_s)
    start_time_s = 0;
end
if nargin < 5 || isempty(options)
    options = ocean_nav.plan_options();
end
s = struct('x_m', start(1), 'y_m', start(2), 'heading_rad', start(3));
capacity = double(options.horizon_steps) + 1;
template = ocean_nav.waypoint_template();
points = ocean_nav.struct_buffer('OceanNavWaypoint', template, capacity);
needed = libpointer('uint64Ptr', uint64(0));
out = libstruct('OceanNavPlanSummary');
status = calllib('ocean_nav', 'ocean_nav_plan', field.Pointer, s, start_time_s, goal(1), goal(2), options, ...
    points, uint64(capacity), needed, out);
if status ~= 0 && status ~= 13 && status ~= 14
    ocean_nav.check(status, 'ocean_nav_plan');
end
waypoints = ocean_nav.read_struct_buffer(points, double(needed.Value), setdiff(fieldnames(template), {'reserved'}, 'stable'));
summary = get(out);
end
