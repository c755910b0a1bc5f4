classdef Field < handle
    %OCEAN_NAV.FIELD A current field (an OceanNavField handle), released when the object is
    %deleted or cleared. Immutable once made.
    %   field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6, ...
    %                                    'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
    %   field = ocean_nav.Field.load_netcdf('WCOFS_subset.nc', 'cell_size_m', 2000);
    %   s = field.sample(x, y, t);   % s.medium, s.u_mps, s.v_mps, s.jacobian_per_s (arrays)
    %   info = field.info();  [x, y] = field.lonlat_to_xy(lon, lat);

    properties (SetAccess = private)
        Handle      % the gateway's uint64 handle of the OceanNavField
        Options     % the options it was made from
    end

    methods (Static)
        function field = load_netcdf(path, varargin)
            %LOAD_NETCDF Loads the ocean current of a NetCDF file (ROMS/CROCO C-grid output or
            %a regular CF lat/lon product) onto a local east-north plane; name-value pairs
            %override ocean_nav.netcdf_options (box, time window, level, resolution, names).
            options = ocean_nav.netcdf_options(varargin{:});
            field = ocean_nav.Field(ocean_nav_mex('field_load_netcdf', char(path), options), options);
        end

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
            field = ocean_nav.Field(ocean_nav_mex('field_new_analytic', options, obstacles), options);
        end
    end

    methods
        function obj = Field(handle, options)
            %FIELD Wraps a handle made by the gateway (use the static constructors).
            obj.Handle = handle;
            obj.Options = options;
        end

        function s = sample(obj, x_m, y_m, t_s)
            %SAMPLE Current at points (x_m, y_m) and times t_s (arrays of one size, or scalars):
            %medium (OceanNavMedium codes; land and outside the domain are not errors), u_mps,
            %v_mps (arrays of the points' shape), and jacobian_per_s(:, :, k) = d(u, v)/d(x, y)
            %at point k.
            shape = ocean_nav.Field.shape_of(x_m, y_m, t_s);
            c = ocean_nav_mex('field_sample', obj.Handle, x_m, y_m, t_s);
            s.medium = reshape(c.medium, shape);
            s.u_mps = reshape(c.u_mps, shape);
            s.v_mps = reshape(c.v_mps, shape);
            n = numel(c.u_mps);
            s.jacobian_per_s = reshape([c.du_dx_per_s, c.dv_dx_per_s, c.du_dy_per_s, c.dv_dy_per_s]', 2, 2, n);
        end

        function info = info(obj)
            %INFO Extent (m, and degrees when geographic), resolution, time span, time steps,
            %start time (Unix s) and reference point (ocean_nav_field_info).
            info = ocean_nav_mex('field_info', obj.Handle);
        end

        function [x_m, y_m] = lonlat_to_xy(obj, lon_deg, lat_deg)
            %LONLAT_TO_XY Longitude/latitude (degrees, arrays of one size) to the plane (m).
            [x_m, y_m] = ocean_nav_mex('field_lonlat_to_xy', obj.Handle, lon_deg, lat_deg);
        end

        function [lon_deg, lat_deg] = xy_to_lonlat(obj, x_m, y_m)
            %XY_TO_LONLAT The plane (m, arrays of one size) to longitude/latitude (degrees).
            [lon_deg, lat_deg] = ocean_nav_mex('field_xy_to_lonlat', obj.Handle, x_m, y_m);
        end

        function delete(obj)
            %DELETE Releases the field (ocean_nav_field_free); runs once, when the object goes.
            if ~isempty(obj.Handle)
                ocean_nav_mex('field_free', obj.Handle);
            end
            obj.Handle = [];
        end
    end

    methods (Static, Access = private)
        function shape = shape_of(varargin)
            shape = [1 1];
            for k = 1:numel(varargin)
                if ~isscalar(varargin{k})
                    shape = size(varargin{k});
                    return
                end
            end
        end
    end
end
