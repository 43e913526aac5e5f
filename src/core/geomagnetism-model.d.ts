/** Types for the one file of the `geomagnetism` package that the engine uses directly. */
declare module 'geomagnetism/lib/model.js' {
  interface ModelOptions {
    epoch: number;
    name?: string;
    start_date?: string | Date;
    end_date?: string | Date;
    n_max: number;
    n_max_sec_var: number;
    main_field_coeff_g: number[];
    main_field_coeff_h: number[];
    secular_var_coeff_g: number[];
    secular_var_coeff_h: number[];
  }
  interface MagneticElements {
    x: number;
    y: number;
    z: number;
    h: number;
    f: number;
    incl: number;
    decl: number;
  }
  class Model {
    constructor(options: ModelOptions);
    point(coords: [number, number, number]): MagneticElements;
  }
  export default Model;
}
