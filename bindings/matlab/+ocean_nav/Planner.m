classdef Planner < handle
    %OCEAN_NAV.PLANNER An iLQR planner (an OceanNavPlanner handle) for one field: repeated
    %solves warm-started from the previous plan, and receding-horizon control. Released when
    %the object is deleted or cleared. Use one planner from one thread at a time.
    %   planner = ocean_nav.Planner(field, ocean_nav.plan_options());
    %   [waypoints, summary, status] = planner.solve([500 500 0], [4500 4200], 0);
    %   u = planner.next_control(state, t_s, [4500 4200]);    % once per step of options.dt_s

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavPlanner
        Options     % its OceanNavPlanOptions
    end

    methods
        function obj = Planner(field, options)
            if nargin < 2 || isempty(options)
                options = ocean_nav.plan_options();
            end
            out = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_planner_new', field.Pointer, options, out);
            ocean_nav.check(status, 'ocean_nav_planner_new');
            obj.Pointer = out.Value;
            obj.Options = options;
        end

        function [waypoints, summary, status] = solve(obj, start, goal, start_time_s)
            %SOLVE Plans like ocean_nav.plan and keeps the plan in the planner.
            if nargin < 4
                start_time_s = 0;
            end
            s = struct('x_m', start(1), 'y_m', start(2), 'heading_rad', start(3));
            out = libstruct('OceanNavPlanSummary');
            status = calllib('ocean_nav', 'ocean_nav_planner_solve', obj.Pointer, s, start_time_s, goal(1), goal(2), out);
            if status ~= 0 && status ~= 13 && status ~= 14
                ocean_nav.check(status, 'ocean_nav_planner_solve');
            end
            summary = get(out);
            waypoints = obj.waypoints();
        end

        function waypoints = waypoints(obj)
            %WAYPOINTS The waypoints of the planner's last plan.
            needed = libpointer('uint64Ptr', uint64(0));
            status = calllib('ocean_nav', 'ocean_nav_planner_waypoints', obj.Pointer, [], uint64(0), needed);
            if status ~= 3                                   % BUFFER_TOO_SMALL: the size is known
                ocean_nav.check(status, 'ocean_nav_planner_waypoints');
            end
            count = double(needed.Value);
            template = ocean_nav.waypoint_template();
            points = ocean_nav.struct_buffer('OceanNavWaypoint', template, count);
            status = calllib('ocean_nav', 'ocean_nav_planner_waypoints', obj.Pointer, points, uint64(count), needed);
            ocean_nav.check(status, 'ocean_nav_planner_waypoints');
            waypoints = ocean_nav.read_struct_buffer(points, count, setdiff(fieldnames(template), {'reserved'}, 'stable'));
        end

        function u = next_control(obj, state, t_s, goal)
            %NEXT_CONTROL The turn rate (rad/s) to command now for the measured STATE at T_S.
            s = struct('x_m', state(1), 'y_m', state(2), 'heading_rad', state(3));
            out = libpointer('doublePtr', 0);
            status = calllib('ocean_nav', 'ocean_nav_planner_next_control', obj.Pointer, s, t_s, goal(1), goal(2), out);
            ocean_nav.check(status, 'ocean_nav_planner_next_control');
            u = out.Value;
        end

        function stats = mpc_stats(obj)
            %MPC_STATS Counters of solves and iterations since the planner was made or reset.
            out = libstruct('OceanNavMpcStats');
            status = calllib('ocean_nav', 'ocean_nav_planner_mpc_stats', obj.Pointer, out);
            ocean_nav.check(status, 'ocean_nav_planner_mpc_stats');
            stats = get(out);
        end

        function reset(obj)
            %RESET Forgets the plan (the next solve starts cold) and clears the counters.
            status = calllib('ocean_nav', 'ocean_nav_planner_reset', obj.Pointer);
            ocean_nav.check(status, 'ocean_nav_planner_reset');
        end

        function delete(obj)
            %DELETE Releases the planner (ocean_nav_planner_free).
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_planner_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end
end
