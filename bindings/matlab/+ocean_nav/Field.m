classdef Field < handle
    %OCEAN_NAV.FIELD A current field (an OceanNavField handle), released when the object is
    %deleted or cleared. Immutable once made.
    %   field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6, ...
    %                                    'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
    %   s = field.sample(x, y, t);   % s.medium, s.u_mps, s.v_mps, s.jacobian_per_s (arrays)

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavField (pass to calllib)
        Options     % the options it was made from (analytic fields)
    end

    methods (Static)
        function field = analytic(kind, varargin)
            %ANALYTIC An analytic field: pattern KIND with name-value overrides of its default
            %options, plus 'obstacles' (a struct array from ocean_nav.obstacle).
            obstacles = [];
            keep = true(size(varargin));
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'obstacles')
                    obstacles = varargin{k + 1};
                    keep(k:k + 1) = false;
                end
            end
            options = ocean_nav.analytic_options(kind, varargin{keep});
            count = numel(obstacles);
            if count == 0
                obstaclePtr = [];
            else
                obstaclePtr = libpointer('OceanNavObstaclePtr', obstacles);
            end
            out = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_field_new_analytic', options, obstaclePtr, uint64(count), out);
            ocean_nav.check(status, 'ocean_nav_field_new_analytic');
            field = ocean_nav.Field(out.Value, options);
        end
    end

    methods
        function obj = Field(pointer, options)
            %FIELD Wraps a handle made by the library (use the static constructors).
            obj.Pointer = pointer;
            obj.Options = options;
        end

        function s = sample(obj, x_m, y_m, t_s)
            %SAMPLE Current at points (x_m, y_m) and times t_s (arrays of one size, or scalars):
            %medium (OceanNavMedium codes; land and outside the domain are not errors), u_mps,
            %v_mps, and jacobian_per_s(:, :, k) = d(u, v)/d(x, y) at point k.
            [x_m, y_m, t_s] = ocean_nav.Field.expand(x_m, y_m, t_s);
            n = numel(x_m);
            s.medium = zeros(size(x_m), 'int32');
            s.u_mps = zeros(size(x_m));
            s.v_mps = zeros(size(x_m));
            s.jacobian_per_s = zeros(2, 2, n);
            out = libstruct('OceanNavCurrentSample');
            for k = 1:n
                status = calllib('ocean_nav', 'ocean_nav_field_sample', obj.Pointer, x_m(k), y_m(k), t_s(k), out);
                ocean_nav.check(status, 'ocean_nav_field_sample');
                s.medium(k) = out.medium;
                s.u_mps(k) = out.u_mps;
                s.v_mps(k) = out.v_mps;
                s.jacobian_per_s(:, :, k) = [out.du_dx_per_s, out.du_dy_per_s; out.dv_dx_per_s, out.dv_dy_per_s];
            end
        end

        function delete(obj)
            %DELETE Releases the field (ocean_nav_field_free); runs once, when the object goes.
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_field_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end

    methods (Static, Access = private)
        function [x, y, t] = expand(x, y, t)
            args = {x, y, t};
            shape = [1 1];
            for k = 1:3
                if ~isscalar(args{k})
                    shape = size(args{k});
                    break
                end
            end
            for k = 1:3
                if isscalar(args{k})
                    args{k} = repmat(args{k}, shape);
                elseif ~isequal(size(args{k}), shape)
                    error('ocean_nav:INVALID_ARGUMENT', 'x_m, y_m and t_s must be scalars or arrays of one size');
                end
            end
            [x, y, t] = args{:};
        end
    end
end
