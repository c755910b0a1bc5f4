classdef Planner < handle
    %OCEAN_NAV.PLANNER An iLQR planner (an OceanNavPlanner handle) for one field: repeated
    %solves warm-started from the previous plan, and receding-horizon control. Released when
    %the object is deleted or cleared.
    %   planner = ocean_nav.Planner(field, ocean_nav.plan_options());
    %   [waypoints, summary, status] = planner.solve([500 500 0], [4500 4200], 0);
    %   u = planner.next_control(state, t_s, [4500 4200]);    % once per step of options.dt_s

    properties (SetAccess = private)
        Handle      % the gateway's uint64 handle of the OceanNavPlanner
        Options     % its plan options
    end

    methods
        function obj = Planner(field, options)
            if nargin < 2 || isempty(options)
                options = ocean_nav.plan_options();
            end
            obj.Handle = ocean_nav_mex('planner_new', field.Handle, options);
            obj.Options = options;
        end

        function [waypoints, summary, status] = solve(obj, start, goal, start_time_s)
            %SOLVE Plans like ocean_nav.plan and keeps the plan in the planner.
            if nargin < 4
                start_time_s = 0;
            end
            [summary, status] = ocean_nav_mex('planner_solve', obj.Handle, start, start_time_s, goal);
            waypoints = obj.waypoints();
        end

        function waypoints = waypoints(obj)
            %WAYPOINTS The waypoints of the planner's last plan (struct of column vectors).
            waypoints = ocean_nav_mex('planner_waypoints', obj.Handle);
        end

        function u = next_control(obj, state, t_s, goal)
            %NEXT_CONTROL The turn rate (rad/s) to command now for the measured STATE at T_S.
            u = ocean_nav_mex('planner_next_control', obj.Handle, state, t_s, goal);
        end

        function stats = mpc_stats(obj)
            %MPC_STATS Counters of solves and iterations since the planner was made or reset.
            stats = ocean_nav_mex('planner_mpc_stats', obj.Handle);
        end

        function reset(obj)
            %RESET Forgets the plan (the next solve starts cold) and clears the counters.
            ocean_nav_mex('planner_reset', obj.Handle);
        end

        function delete(obj)
            %DELETE Releases the planner (ocean_nav_planner_free).
            if ~isempty(obj.Handle)
                ocean_nav_mex('planner_free', obj.Handle);
            end
            obj.Handle = [];
        end
    end
end
