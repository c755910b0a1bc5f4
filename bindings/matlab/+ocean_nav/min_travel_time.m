function [t_star_s, path, info] = min_travel_time(field, start, goal, speed_mps, start_time_s, options)
%OCEAN_NAV.MIN_TRAVEL_TIME The minimum travel time (s) from START [x_m y_m] leaving at
%START_TIME_S to GOAL [x_m y_m] for a vehicle of through-water speed SPEED_MPS with free
%heading (a lower bound for any turn-rate-limited vehicle), by a forward-reachability level set
%(ocean_nav_min_travel_time); PATH is the time-optimal path (struct of column vectors t_s,
%x_m, y_m, heading_rad). A goal out of reach raises 'ocean_nav:UNREACHABLE'.
if nargin < 5 || isempty(start_time_s)
    start_time_s = 0;
end
if nargin < 6
    options = [];
end
[t_star_s, path, info] = ocean_nav_mex('min_travel_time', field.Handle, start, start_time_s, goal, speed_mps, options);
end
