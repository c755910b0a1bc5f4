function [t_star_s, path, info] = min_travel_time(field, start, goal, speed_mps, start_time_s, options)
%OCEAN_NAV.MIN_TRAVEL_TIME The minimum travel time (s) from START [x_m y_m] leaving at
%START_TIME_S to GOAL [x_m y_m] for a vehicle of through-water speed SPEED_MPS with free
%heading (a lower bound for any turn-rate-limited vehicle), by a forward-reachability level set
%(ocean_nav_min_travel_time); PATH is the time-optimal path (struct of column vectors t_s,
%x_m, y_m, heading_rad). A goal out of reach raises 'ocean_nav:UNREACHABLE'.
if nargin < 5 || isempty(start_time_s)
    start_time_s = 0;
end
if nargin < 6 || isempty(options)
    options = ocean_nav.min_travel_time_options();
end
capacity = floor(options.horizon_s / options.path_interval_s) + 3;
template = struct('t_s', 0, 'x_m', 0, 'y_m', 0, 'heading_rad', 0);
points = ocean_nav.struct_buffer('OceanNavPathPoint', template, capacity);
t_star = libpointer('doublePtr', 0);
needed = libpointer('uint64Ptr', uint64(0));
out = libstruct('OceanNavMinTravelTimeInfo', struct('struct_size', ocean_nav.struct_size('OceanNavMinTravelTimeInfo')));
status = calllib('ocean_nav', 'ocean_nav_min_travel_time', field.Pointer, start(1), start(2), start_time_s, ...
    goal(1), goal(2), speed_mps, options, t_star, points, uint64(capacity), needed, out);
ocean_nav.check(status, 'ocean_nav_min_travel_time');
t_star_s = t_star.Value;
path = ocean_nav.read_struct_buffer(points, double(needed.Value), fieldnames(template));
info = get(out);
end
